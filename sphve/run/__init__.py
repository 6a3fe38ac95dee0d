"""The run loop: one object owns when a run ends and why it stops (`control.RunControl`), one loop
advances a simulation through its actions (`loop.advance`), and `sphve run`, `sphve stability`, the
validation cases and `sphve bench` all go through it."""
