# Parameters of the sim node (fql_sim/sim). Pass with
#   --ros-args --params-file params/sim.yaml
/**/sim:
  ros__parameters:
    mode: lockstep            # lockstep: one step per cmd_vel (training); realtime: rate_hz
    rate_hz: 10.0             # realtime: steps per second on the latest command
    lockstep_timeout: 0.2     # s before an unanswered scan is published again
    seed: 0                   # seed of the random map and of the starts
    field_of_view: 0.26       # rad, Range.field_of_view (a 15 degree cone)
    frame_id: map             # frame of the map and of ~/pose
    size: 40                  # cells per side of a random map
    cell_m: 0.1               # m per cell: 40 cells make a 4 m arena
    clusters: 8               # obstacle blobs in a random map
    cluster_radius: 3.0       # blob radius in cells
    density: 0.7              # probability that a cell inside a blob is filled
    map_path: ''              # a fixed map (.npy, or text rows of 0/1); empty: random
    new_map_on_reset: false   # ~/reset also draws a new random map
    sonar_angles_deg: [45.0, 0.0, -45.0]  # left, front, right sonar directions (+ is left)
    cone_deg: 0.0             # sonar cone; 0 casts one ray, else the minimum over 3 rays
    min_range_m: 0.02         # below this a reading is -inf (too close)
    max_range_m: 2.5          # past this a reading is +inf (nothing in range)
    noise_m: 0.0              # std dev of Gaussian range noise, m
    dropout: 0.0              # probability that a reading is lost (+inf: no echo)
    turn_deg: 45.0            # rotation of one turn; must divide 360
    forward_cells: 1          # cells of one forward step
