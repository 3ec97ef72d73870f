"""The machine model: conventions (with the nominal joint rates), kinematics, cylinder
geometry, hydraulic rates, the site layout, the URDF generator, and the argument checks shared
by all pure layers. Pure Python (numpy only); no pydrake."""
