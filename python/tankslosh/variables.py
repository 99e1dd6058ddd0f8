"""The names of TankSlosh.fmu's inputs and outputs (README.md, "Variables").

They are fixed by modelDescription/modelDescription.xml; the motion library orders its pose,
velocity and acceleration rows like the inputs here, and the wrapper and the analyses address
the outputs by these names.
"""

from __future__ import annotations

from typing import List

#: The pose inputs: position of the tank origin [m] and intrinsic z-y-x angles [rad].
POSE_INPUTS: List[str] = ["tank.x", "tank.y", "tank.z", "tank.roll", "tank.pitch", "tank.yaw"]
#: The velocity inputs (used when motion.velocityInputs = true): world frame [m/s], [rad/s].
VELOCITY_INPUTS: List[str] = ["tank.vx", "tank.vy", "tank.vz", "tank.wx", "tank.wy", "tank.wz"]
#: All inputs, in this order in every input table.
INPUTS: List[str] = POSE_INPUTS + VELOCITY_INPUTS

AXES = ("x", "y", "z")
FORCE: List[str] = [f"force.{a}" for a in AXES]
MOMENT: List[str] = [f"moment.{a}" for a in AXES]
CENTROID: List[str] = [f"centroid.{a}" for a in AXES]
FORCE_TANK: List[str] = [f"forceTank.{a}" for a in AXES]
MOMENT_TANK: List[str] = [f"momentTank.{a}" for a in AXES]
CENTROID_TANK: List[str] = [f"centroidTank.{a}" for a in AXES]
LIQUID: List[str] = [
    "liquid.mass",
    "liquid.volumeError",
    "liquid.kineticEnergy",
    "liquid.potentialEnergy",
    "liquid.volume",
    "liquid.minJacobian",
    "contact.maxPenetration",
    "liquid.maxRelativeSpeed",
]
#: The force of the liquid on the tank averaged over the last communication step (its impulse
#: divided by the step, world frame): what a coupled master feeds back to conserve momentum.
FORCE_MEAN: List[str] = [f"forceMean.{a}" for a in AXES]
#: Every Real output of the FMU.
OUTPUTS: List[str] = FORCE + MOMENT + CENTROID + FORCE_TANK + MOMENT_TANK + CENTROID_TANK + LIQUID + FORCE_MEAN

#: The FMU's model identifier (the name of the .fmu and of its shared library).
MODEL_IDENTIFIER = "TankSlosh"

#: The vehicle-band option (README, "Forces in the vehicle band"; docs/decisions.md,
#: "Dilatation moments"): water's bulk modulus on each element's linear dilatation and a wall
#: contact that does not bounce. Not the default: it costs 3-4 times the default's work.
VEHICLE_BAND_OPTION = {"liquid.dilatationModulus": 2.2e9, "contact.huntCrossley": 300.0}

#: The Newton iteration without its two rough shortcuts (README, "Reproducibility across
#: masters"): results a smooth function of the inputs, so that runs whose inputs differ by
#: round-off stay together; 16 % more time on the lateral paper scene.
SMOOTH_NEWTON = {"solver.singlePrecision": False, "solver.secantUpdates": False}
