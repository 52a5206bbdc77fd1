# The reference file: a 16-rotor FTA (a rigid 1-assembly of four Tetracopters) hovering at 1.5 m,
# every section commented. (`make run` flies scenarios/dock_level1.yaml and renders it.)
#
# A scenario file is YAML. Only `format` is required: every other key has a default, and the
# full list of keys, units and ranges is in docs/scenarios.md. Units are SI (m, kg, s, rad)
# except angles in degrees where a key says `_deg`. Unknown or misspelled keys are errors.
format: ftasim/1
name: default
description: Rigid 1-assembly (16 rotors), collapsed into one body, at rest at 1.5 m for 10 s.

# The elementary module (the Tetracopter). Everything left out keeps the defaults of
# PHYSICS.md 1b; here the latch hardware is stated only to show the shape of a section.
module:
  latch:
    mass_kg: 0.035   # per module; with it a 1-assembly weighs the paper's 3.1 kg
    mode: auto       # auto: on in assemblies (level >= 1), off for a lone module

# The target assembly: level n has 4^n modules (level 1: 4 modules, 16 rotors).
assembly:
  level: 1
  representation: collapsed   # one rigid body with a compound collider (fastest)

# The bodies at the start. One body of level 1 made of modules 0..3: the assembly is
# already rigid. position_m is the body's geometric centre in the world frame (z up).
initial:
  - level: 1
    first_module: 0
    position_m: [0, 0, 1.5]
    rpy_deg: [0, 0, 0]            # roll, pitch, yaw (Z-Y-X), degrees
    velocity_m_s: [0, 0, 0]
    angular_velocity_rad_s: [0, 0, 0]

sim:
  duration_s: 10
  physics_rate_hz: 1000
  control_rate_hz: 500     # the physics rate must be a whole multiple of it
  record_rate_hz: 50       # likewise
  seed: 1                  # --seed on the command line overrides it

outputs:
  dir: out                 # --out on the command line overrides it
