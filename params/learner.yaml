# Parameters of the learner node (fql_policy/learner). Pass with
#   --ros-args --params-file params/learner.yaml
# A trained table (params/q_table.yaml) can be given as a second --params-file.
# Written by python -m fql_policy.params_files from the node's declarations.
/**/learner:
  ros__parameters:
    fusion: fql               # how the rules fuse and learn: paper, fql or crisp
                              # (docs/results.md)
    alpha0: 0.05              # eq. 8 initial learning rate
    epsilon0: 0.02            # eq. 8 initial exploration rate
    gamma: 0.9                # discount factor (the paper gives none)
    active_threshold: 0.001   # normalised activation below which a state is inactive
    clock: episode            # what t in eq. 8 counts: episode (steps this episode) or
                              # total
    learning: true            # learn online; false runs the table greedily: no exploration,
                              # no updates
    fuzzy_reward: true        # eq. 6-7 reward per step; false: 0 per step (the Fig. 5
                              # baseline)
    collision_penalty: -100.0 # reward of a collision (terminal)
    turn_cost: 2.0            # subtracted from a turn's reward; 0: the paper's reward
    new_cell_reward: 0.0      # added for a stride onto a 10 cm cell of odom not visited in
                              # the episode (needs odometry); 0: the paper's reward
    collision_distance: 0.02  # m: a reading below this (or -inf) is a collision
    clear_distance: 0.15      # m: without a reset service, turn away until every reading is
                              # above this
    steps_per_episode: 100    # episode length; reaching it is truncation, not failure
    # commit_turns: false     # running a table (learning:=false): no turn reverses the last
                              # one before a forward step, so a memoryless table cannot
                              # dither left-right (docs/results.md, Robustness); unless
                              # given, as the table's run.commit_turns says
    # roam: false             # running a table (learning:=false): seeded random turns where
                              # the table would walk on, never near an obstacle, so it does
                              # not walk one loop for ever (fql_policy.roam); unless given,
                              # as the table's run.roam says
    roam_turns_max: 6         # the most turns of a bout (each turn_deg: 15 degrees on the
                              # robot)
    roam_wander_p: 0.02       # chance a step, in the open, that a bout begins
    roam_clear_m: 0.4         # m: a bout turns only while every reading is beyond this
    roam_open_m: 1.0          # m: the open, where a wander bout may begin: every reading
                              # beyond this
    # look: false             # running a table (learning:=false): turns each way and back
                              # after look_every strides straight, and look_start times
                              # before its first stride, for smooth walls met at a glancing
                              # angle, which three sonars 45 degrees apart miss
                              # (fql_policy.roam); unless given, as the table's run.look
                              # says
    look_every: 12            # strides walked straight before a look: turns each way and
                              # back, for smooth walls met at a glancing angle
    look_turns: 1             # turns each way of a look (each turn_deg: 15 degrees on the
                              # robot)
    look_clear_m: 0.4         # m: a look turns only while every reading is beyond this
    look_start: 2             # looks before the first stride of a run, and again after a
                              # contact, an episode's end or a stale scan (2: one each way)
    max_episodes: 0           # save and exit after this many episodes; 0 runs until Ctrl-C
    sensor_timeout: 0.5       # s without a whole scan before the robot is stopped
    # sonar_hold_scans: 0     # hold the last near reading over this many lost echoes
                              # (+inf); 0: no filter (the ideal sonar loses none); the
                              # robot's table uses 3 (docs/results.md, Robustness); unless
                              # given: running a table, its recipe's
    # sonar_hold_below_m: 1.0 # m: only a lost echo after a reading nearer than this is
                              # held; unless given: running a table, its recipe's
    sonar_contact_below_m: 0.0 # m: walking forward, a front echo lost after a reading
                              # nearer than this is contact (a collision); 0: off. For the
                              # sim, whose HC-SR04 loses half its echoes at contact
                              # (train_robot.yaml: 0.1); off on the robot, where a touch and
                              # an echo lost 4 cm short of one sound alike (docs/results.md,
                              # Contacts)
    # sonar_memory: false     # remember where echoes came from, moved with the odometry on
                              # odom (fql_sonar.sonar_memory): a wall that the heading has
                              # made silent stays near; without fresh odometry it falls back
                              # to the live readings; unless given: learning, off; running a
                              # table, as its run.sonar_memory says
    # memory_keep_m: 1.0      # m walked before a remembered echo is forgotten; unless
                              # given: running a table, its recipe's
    # memory_keep_scans: 100  # scans before a remembered echo is forgotten; unless given:
                              # running a table, its recipe's
    # memory_sector_deg: 45.0 # half-width of a side sensor's sector, degrees (45: round to
                              # beside the robot); unless given: running a table, its
                              # recipe's
    # memory_front_sector_deg: 15.0 # half-width of the front sensor's sector, degrees: its
                              # sonar's own beam; unless given: running a table, its
                              # recipe's
    # memory_block_m: 0.12    # m: an echo this near, anywhere ahead of the side-to-side
                              # axis, is in the front sector too: a stride would hit it;
                              # unless given: running a table, its recipe's
    # memory_path_m: 0.0      # m: an echo ahead within this of the robot's line of travel
                              # is in the front sector too (0: off); unless given: running a
                              # table, its recipe's
    # memory_beam_deg: 15.0   # half-width of the beam a finite reading clears, degrees;
                              # unless given: running a table, its recipe's
    # memory_below_m: 1.0     # m: only echoes nearer than this are remembered; unless
                              # given: running a table, its recipe's
    # memory_clear_margin_m: 0.05 # m: a finite reading clears the echoes nearer than it by
                              # more than this; unless given: running a table, its recipe's
    memory_mounts_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0] # m: x, y (body frame, x forward) of the
                              # left, front and right sonars, where the memory places and
                              # reads echoes from; run_robot.sh sets the calibration's
                              # sonar_mounts; 0: the centre, where the sim's grid world
                              # casts
    odom_timeout: 0.5         # s: odometry older than this turns the memory off
    odom_frame: odom          # the frame_id odometry must have (REP 105)
    base_frame: base_link     # the child_frame_id odometry must have (REP 105)
    odom_max_step_m: 0.25     # m: a pose further than this from the last one is refused (a
                              # sim step or a gait cycle moves a few cm); after odom_timeout
                              # of refusals a pose is taken anew
    odom_ahead_s: 1.0         # s: a pose stamped further ahead of this node's clock is
                              # refused
    stamp_tolerance: 0.0      # s allowed between the three stamps of one scan (0: equal, as
                              # the sim stamps)
    linear_speed: 0.1         # m/s published for forward
    angular_speed: 0.8        # rad/s published for a turn (+ is left, REP 103)
    reset_service: sim/reset  # std_srvs/Trigger called at episode ends (relative: the sim
                              # of this namespace); empty on the robot
    save_path: q_table.yaml   # where the Q-table is saved (autosave, ~/save, Ctrl-C,
                              # SIGTERM)
    autosave_steps: 5000      # learning steps between saves; 0 saves only on exit
    log_every: 10             # episodes between progress lines and ~/stats messages
    seed: 0                   # seed of the exploration
    # run.sonar_memory: false # how the table runs (learning:=false): sonar_memory unless
                              # given; saved with the table
    # run.commit_turns: false # how the table runs (learning:=false): commit_turns unless
                              # given; saved with the table
    # run.roam: false         # how the table runs (learning:=false): roam unless given;
                              # saved with the table
    # run.look: false         # how the table runs (learning:=false): look unless given;
                              # saved with the table
