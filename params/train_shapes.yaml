# The learner over ROS in the world of the CR-6 as built (docs/usage.md, "The CR-6 as
# built"), layered over sim.yaml, learner.yaml and train_robot.yaml (as the shapes soak,
# tests/bench/bench_soak.py --shapes, runs it). The main job trains its table headless:
# bash ros2_ws/train_sim.sh.
/**/sim:
  ros__parameters:
    world: shapes             # its footprint and sonar mounts among traced walls and legs,
                              # the sonar per kind of target (fql_sim.echoes)
    sonar_box: true           # each episode draws the sonar numbers no measurement pins
                              # down from their box (fql_sim.echoes.SONAR_BOX)
    cell_m: 0.15              # family maps drawn for the 44 cm robot
    map_family: indoor        # every indoor kind: rooms, corridors, legs, furniture, slants
