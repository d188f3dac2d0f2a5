# Parameters of the sim node (fql_sim/sim). Pass with
#   --ros-args --params-file params/sim.yaml
/**/sim:
  ros__parameters:
    mode: lockstep            # lockstep: one step per cmd_vel (training); realtime: rate_hz
    rate_hz: 10.0             # realtime: steps per second on the latest command
    lockstep_timeout: 0.2     # s before an unanswered scan is published again
    seed: 0                   # seed of the random map and of the starts
    # field_of_view: rad, Range.field_of_view; default: the preset's cone_deg, or 0.26 (an
    # HC-SR04's 15 degrees) where the model casts one ray
    frame_id: map             # frame of the map and of ~/pose
    size: 40                  # cells per side of a random map
    cell_m: 0.1               # m per cell: 40 cells make a 4 m arena
    clusters: 8               # obstacle blobs in a random map
    cluster_radius: 3.0       # blob radius in cells
    density: 0.7              # probability that a cell inside a blob is filled
    map_path: ''              # a fixed map (.npy, or text rows of 0/1); empty: random
    map_family: blobs         # random maps: blobs (above), rooms, corridors, pillars,
                              # furniture, slanted, or indoor (each map one of those)
    odom_stride_sd: 0.05      # odometry on odom: stride scale error, drawn once an episode
    odom_turn_sd_deg: 2.0     # odometry: error of each turn, degrees (std dev)
    odom_slip_m: 0.005        # odometry: slip of each stride, m (std dev, along and across)
    new_map_on_reset: false   # ~/reset also draws a new random map
    sonar_angles_deg: [45.0, 0.0, -45.0]  # left, front, right sonar directions (+ is left)
    # The sonar model: a preset (fql_sim.sonar: ideal is the paper's, hc_sr04 the robot's),
    # whose effects each parameter below, when set, overrides. Default: the preset's value.
    sonar_preset: ideal
    #   cone_deg      beam width, degrees; 0 casts one ray        ideal 0     hc_sr04 30
    #   cone_rays     rays that sample the beam                   ideal 3     hc_sr04 9
    #   specular_deg  no echo off a flat face met past this       ideal 90    hc_sr04 30
    #   edge_m        unless hit this near its edge, m            ideal 0     hc_sr04 0.03
    #   min_range_m   nearer: -inf (too close)                    ideal 0.02  hc_sr04 0.02
    #   max_range_m   farther: +inf (no echo)                     ideal 2.5   hc_sr04 4.0
    #   noise_m       std dev of Gaussian range noise, m          ideal 0     hc_sr04 0.01
    #   dropout       probability that an echo is lost            ideal 0     hc_sr04 0.02
    #   crosstalk     probability of a spurious short reading     ideal 0     hc_sr04 0.01
    #   quantum_m     readings rounded to this, m                 ideal 0     hc_sr04 0.01
    #   contact_loss  at contact the front hears nothing (+inf)   ideal 0     hc_sr04 0.5
    # Motion (fql_sim.motion): grid is the paper's, continuous the gait's. Its sizes,
    # when set, override the mode's:
    motion: grid
    #   turn_deg       one turn, degrees                          grid 45     continuous 15
    #   forward_cells  grid: cells of one forward step            grid 1
    #   stride_m       continuous: one forward step, m                        continuous 0.04
    #   body_radius_m  continuous: the robot's radius, m                      continuous 0.05
