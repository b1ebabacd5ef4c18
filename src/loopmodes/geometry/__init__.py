"""What the mechanism looks like: the solid model of its bodies (`solid`).

Below both `loopmodes.views` (pictures, the viewer, the report) and `loopmodes.export`
(glTF, MJCF), which draw or write the same parts; it uses only the model and the
kinematics.
"""
