"""The manipulator6d regime: the joint space [−π, π]⁶ of the paper's 6-DOF arm among spheres."""
