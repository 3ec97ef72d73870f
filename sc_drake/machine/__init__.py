"""The machine model: conventions, kinematics, cylinder geometry, hydraulic rates, the site
layout and the URDF generator. Pure Python (numpy only); no pydrake."""
