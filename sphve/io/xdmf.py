"""XDMF sidecar of an H5MD file, so that ParaView and VisIt open the particle frames directly.

One temporal collection of polyvertex grids, one per frame, pointing into the frame segment files
(not through the virtual datasets of the index: every XDMF reader reads a plain dataset). Rewritten
atomically with the index after every frame.
"""

import os
from xml.sax.saxutils import quoteattr

#: H5MD element -> (XDMF attribute name, AttributeType) for the attributes the sidecar lists.
ATTRIBUTES = {"velocity": ("velocity", "Vector"), "species": ("species", "Scalar"),
              "conformation_trace": ("Tr(c)", "Scalar"), "density": ("density", "Scalar"),
              "id": ("id", "Scalar"), "body": ("body", "Scalar")}
_NUMBER = {"float64": ("Float", 8), "float32": ("Float", 4), "int64": ("Int", 8), "int32": ("Int", 4),
           "int8": ("Char", 1)}


def sidecar_path(path):
    """``out/sphve.h5`` -> ``out/sphve.xmf``."""
    return os.path.splitext(path)[0] + ".xmf"


def _item(ref, dims, dtype):
    kind, size = _NUMBER[str(dtype)]
    return (f'<DataItem Dimensions="{dims}" NumberType="{kind}" Precision="{size}" Format="HDF">'
            f"{ref}</DataItem>")


def xdmf_text(segdir_name, frames, n_total, elements):
    """The sidecar for ``frames`` [(segment file, step, time)]; ``elements`` maps the stored element names
    to their numpy dtypes (position must be among them for a grid)."""
    lines = ['<?xml version="1.0" ?>', '<Xdmf Version="3.0">', "<Domain>",
             '<Grid Name="particles" GridType="Collection" CollectionType="Temporal">']
    for seg, step, time in frames:
        base = f"{segdir_name}/{seg}"
        lines.append(f'<Grid Name={quoteattr(f"step {step}")} GridType="Uniform">')
        lines.append(f'<Time Value="{time!r}"/>')
        lines.append(f'<Topology TopologyType="Polyvertex" NumberOfElements="{n_total}"/>')
        lines.append('<Geometry GeometryType="XYZ">'
                     + _item(f"{base}:/position", f"{n_total} 3", elements["position"]) + "</Geometry>")
        for name, (label, kind) in ATTRIBUTES.items():
            if name not in elements:
                continue
            dims = f"{n_total} 3" if kind == "Vector" else f"{n_total}"
            lines.append(f'<Attribute Name={quoteattr(label)} AttributeType="{kind}" Center="Node">'
                         + _item(f"{base}:/{name}", dims, elements[name]) + "</Attribute>")
        lines.append("</Grid>")
    lines += ["</Grid>", "</Domain>", "</Xdmf>", ""]
    return "\n".join(lines)


def write_sidecar(path, segdir_name, frames, n_total, elements):
    """Write the sidecar of index ``path`` to a temporary name and rename it into place."""
    if "position" not in elements:
        return None
    target = sidecar_path(path)
    with open(target + ".tmp", "w") as f:
        f.write(xdmf_text(segdir_name, frames, n_total, elements))
    os.replace(target + ".tmp", target)
    return target
