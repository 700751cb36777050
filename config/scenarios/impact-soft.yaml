# An example scenario file (README "The first hour"): the impact experiment on a robot config of
# your own, with modeled sensors and a given seed. Run it with
#   flexctl sim --scenario config/scenarios/impact-soft.yaml --out runs/impact-soft
scenario: impact
# A robot config (a path relative to this file): its controller: section replaces the paper's
# Table II gains for impact, and the summary's "gains" says so. Omit it for the project's lwr7.
config: ../robots/lwr7/robot.yaml
sensors: modeled          # the config's encoder and torque-sensor models (ideal: exact readings)
seed: 7                   # the sensor noise and the bus's loss draws
transport: can            # node and boards over the simulated CAN bus (direct: in process)
