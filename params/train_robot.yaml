# Training for the CR-6: the sim as the robot hears and walks, and the learner settings
# that survive it (docs/results.md, "Robustness"). Layered over sim.yaml and learner.yaml:
#   sim     --ros-args --params-file params/sim.yaml --params-file params/train_robot.yaml
#   learner --ros-args --params-file params/learner.yaml --params-file params/train_robot.yaml
# bash ros2_ws/train_sim.sh --world robot trains this way; --world paper trains without it;
# the main job (--world shapes) spells its learner settings out for train_batch.
/**/sim:
  ros__parameters:
    sonar_preset: hc_sr04     # cone, specular loss, noise, loss, crosstalk, whole cm
    motion: continuous        # the gait's 4 cm strides and 15 degree turns, off the grid
    new_map_on_reset: true    # a new room every episode: the table must generalise
    map_family: corridors     # corridors 50-100 cm wide, loops, T-junctions, dead ends: where
                              # walking between near walls is safe and pays. Trained on blobs
                              # the table turned in every corridor (docs/results.md, "Rooms")
/**/learner:
  ros__parameters:
    sonar_hold_scans: 3       # the filter in the loop, as on the robot (run_robot.sh)
    sonar_contact_below_m: 0.1 # the sim loses half the echoes at contact: a front echo lost
                              # after a reading nearer than this, walking, is a collision
    collision_penalty: -1000.0 # a lost echo makes walls surprise it: collisions must weigh
                              # more (docs/results.md, "Rooms": -500 to -2000 measured)
    gamma: 0.95               # 15 degree turns: avoiding takes several steps to pay off
    turn_cost: 10.0           # walking must pay: at 3 the table turned in place more than
                              # it walked; 6-20 measured, 10 walks most for its survival
    new_cell_reward: 10.0     # and going somewhere too: a stride onto ground not yet visited;
                              # 10 walked more than 0 on every map family, as safely (15, 20:
                              # more walking, less survival; docs/results.md, "What was tried")
    steps_per_episode: 200    # 8 m of walking per episode at 4 cm a stride
    run:                      # how the robot runs the table, kept in its file: with the
      sonar_memory: true      # sonar memory on its odometry, committed turns (docs/results.md,
      commit_turns: true      # "Rooms"), and roaming, so that it does not walk one loop
      roam: true              # for ever ("Coverage")
