"""The dimensionless numbers of a scene (De, beta, Re, Ma, blockage or solid fraction), computed from its
parameters: what each benchmark scene's header states, and what `sphve plan` prints.

Shear scenes (one wall pair normal to z, moving along x) use the shear rate gamma = (V_high - V_low)/H, the
sphere radius a and the fastest wall speed V: De = lambda gamma, Re = rho gamma a^2/eta_t, Ma = V/c_s,
blockage 2a/H. Settling scenes (spheres with an external force, no moving wall) use the isolated-sphere
Stokes velocity V_s = |F|/(6 pi eta_t a): Re = rho a V_s/eta_t, Ma = V_s/c_s, De = lambda V_s/(L_x/2) (the
paper's definition for its benchmark D) and the solid volume fraction. Lees-Edwards scenes with spheres
(`[shear]`) use the imposed rate: Wi = De = lambda gamma, Re = rho gamma a^2/eta_t, Ma = gamma L_z/(2 c_s)
(the images' speed) and the solid volume fraction phi.
"""

import math


def dimensionless(scene):
    """A dict of the scene's flow kind and its numbers (see the module docstring); {} for a scene that is
    neither a shear nor a settling scene (no spheres, or no wall pair and no force)."""
    fl, dom = scene.fluid, scene.domain
    out = {"beta": fl.beta}
    lam = fl.relaxation_time if fl.polymer else 0.0
    if not scene.spheres:
        return {}
    a = scene.spheres[0].radius
    moving = [w for w in scene.walls if any(w.velocity_low) or any(w.velocity_high)]
    forced = [s for s in scene.spheres if any(s.force)]
    solid = sum(4.0 / 3.0 * math.pi * s.radius ** 3 for s in scene.spheres)
    if scene.shear is not None:
        gamma = scene.shear.rate
        out.update(kind="bulk shear", gamma=gamma, De=lam * abs(gamma),
                   Re=fl.rho * abs(gamma) * a * a / fl.eta, Ma=abs(gamma) * dom.size[2] / (2 * fl.c_s),
                   solid_fraction=solid / math.prod(dom.size))
    elif len(moving) == 1 and moving[0].normal == "z":
        w = moving[0]
        H = dom.size[2]
        gamma = (w.velocity_high[0] - w.velocity_low[0]) / H
        V = max(math.sqrt(sum(v * v for v in w.velocity_low)), math.sqrt(sum(v * v for v in w.velocity_high)))
        out.update(kind="shear", gamma=gamma, De=lam * abs(gamma), Re=fl.rho * abs(gamma) * a * a / fl.eta,
                   Ma=V / fl.c_s, blockage=2 * a / H)
    elif forced and not moving:
        F = math.sqrt(sum(f * f for f in forced[0].force))
        vs = F / (6 * math.pi * fl.eta * a)
        out.update(kind="settling", V_s=vs, De=lam * vs / (0.5 * dom.size[0]), Re=fl.rho * a * vs / fl.eta,
                   Ma=vs / fl.c_s, solid_fraction=solid / math.prod(dom.size))
    else:
        return {}
    return out


def describe(numbers):
    """One line for `sphve plan`: the numbers with the definitions they use."""
    if not numbers:
        return ""
    if numbers["kind"] == "bulk shear":
        return (f"bulk shear (Lees-Edwards): gamma = {numbers['gamma']:.4g}, Wi = lambda gamma = "
                f"{numbers['De']:.3g}, beta = {numbers['beta']:.3g}, Re = rho gamma a^2/eta_t = "
                f"{numbers['Re']:.3g}, Ma = gamma L_z/(2 c_s) = {numbers['Ma']:.3g}, "
                f"phi = {numbers['solid_fraction']:.3g}")
    if numbers["kind"] == "shear":
        return (f"shear: gamma = {numbers['gamma']:.4g}, De = lambda gamma = {numbers['De']:.3g}, "
                f"beta = {numbers['beta']:.3g}, Re = rho gamma a^2/eta_t = {numbers['Re']:.3g}, "
                f"Ma = V/c_s = {numbers['Ma']:.3g}, blockage 2a/H = {numbers['blockage']:.3g}")
    return (f"settling: V_s = F/(6 pi eta_t a) = {numbers['V_s']:.4g}, De = lambda V_s/(L_x/2) = "
            f"{numbers['De']:.3g}, beta = {numbers['beta']:.3g}, Re = rho a V_s/eta_t = {numbers['Re']:.3g}, "
            f"Ma = V_s/c_s = {numbers['Ma']:.3g}, solid fraction = {numbers['solid_fraction']:.3g}")
