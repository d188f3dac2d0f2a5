# Parameters of the sim node (fql_sim/sim). Pass with
#   --ros-args --params-file params/sim.yaml
# Written by python -m fql_policy.params_files from the node's declarations.
/**/sim:
  ros__parameters:
    world: grid               # grid (the paper's cells, a disc robot) or shapes (the CR-6's
                              # footprint and sonar mounts among traced walls and circles,
                              # continuous motion)
    sonar_box: false          # shapes: each episode draws the sonar numbers that no
                              # measurement pins down from their box
                              # (fql_sim.echoes.SONAR_BOX)
    sonar_box_path: ''        # sonar_box: the box with the numbers you measured narrowed
                              # (YAML: name: {low, high, why};
                              # fql_sim.echoes.load_sonar_box); '': SONAR_BOX
    echo_plane_deg: 20.0      # shapes: a plane heard within this of its normal near the
                              # sensor, degrees (the whole measured curve moves with it)
    echo_beam_deg: 20.0       # shapes: half-width of the beam for corners, edges and
                              # cylinders, degrees
    echo_edge_m: 0.5          # shapes: convex edges heard out to this, m
    echo_cylinder_m: 2.3      # shapes: cylinders (legs) heard out to this, m
    calibration_path: ''      # shapes: the robot's calibration (YAML; its legs give the
                              # footprint, its sonar_mounts where the sonars sit); '': the
                              # installed params/cr6_calibration.yaml, as the driver has it
    mode: lockstep            # lockstep (wait for each command) or realtime (step at
                              # rate_hz)
    rate_hz: 10.0             # realtime mode: steps per second
    lockstep_timeout: 0.2     # lockstep: seconds before an unanswered scan is resent
    seed: 0                   # seed of the map and of the starts
    frame_id: map             # frame of the map and the pose
    size: 40                  # cells per side of a random map
    clusters: 8               # obstacle blobs in a random map
    cluster_radius: 3.0       # blob radius in cells
    density: 0.7              # fill probability inside a blob
    map_path: ''              # a fixed map (.npy, 0/1 text, or a ROS map: map_server YAML
                              # with its PGM or PNG, resampled to cell_m); empty for a
                              # random one
    map_family: blobs         # random maps of this kind: one of blobs, rooms, corridors,
                              # pillars, furniture, slanted, indoor (fql_sim.rooms)
    odom_stride_sd: 0.05      # odometry: stride scale error (std dev, drawn once an
                              # episode)
    odom_turn_sd_deg: 2.0     # odometry: error of each turn, degrees (std dev)
    odom_slip_m: 0.005        # odometry: slip of each stride, m (std dev, along and across)
    new_map_on_reset: false   # ~/reset also draws a new random map
    sonar_angles_deg: [45.0, 0.0, -45.0] # left, front, right sonar directions (degrees,
                              # +left)
    # sonar_preset: ideal     # sonar model: one of ['hc_sr04', 'ideal'] (default ideal with
                              # world grid, hc_sr04 with world shapes); the effect
                              # parameters (cone_deg, dropout, ...) default to its values
    # motion: grid            # motion: one of ['continuous', 'grid'] (default grid with
                              # world grid, continuous with world shapes); turn_deg and
                              # stride_m default to its sizes
    # cell_m: m, the size of a map's cells; default 0.1, and 0.15 with world shapes (family
    # maps for the 44 cm CR-6)
    # field_of_view: rad, Range.field_of_view; default: the cone_deg, or an HC-SR04's 15
    # degrees where the model casts one ray
    # The sonar preset's effects (fql_sim.sonar), each a parameter that overrides the
    # preset's value:
    #   cone_deg (ideal 0.0, hc_sr04 30.0): beam width in degrees (0: one ray)
    #   cone_rays (ideal 3, hc_sr04 9): rays that sample the beam; the nearest echo wins
    #   specular_deg (ideal 90.0, hc_sr04 30.0): no echo off a flat face met past this
    #     incidence, degrees (90: always an echo)
    #   edge_m (ideal 0.0, hc_sr04 0.03): but a face hit this near its edge echoes from any
    #     angle, m
    #   min_range_m (ideal 0.02, hc_sr04 0.02): nearer than this a reading is -inf (too
    #     close), m
    #   max_range_m (ideal 2.5, hc_sr04 4.0): past this a reading is +inf (no echo), m
    #   noise_m (ideal 0.0, hc_sr04 0.01): std dev of Gaussian range noise, m
    #   dropout (ideal 0.0, hc_sr04 0.02): probability that an echo is lost at random (+inf)
    #   crosstalk (ideal 0.0, hc_sr04 0.01): probability of a spurious short reading
    #   quantum_m (ideal 0.0, hc_sr04 0.01): readings rounded to this, m (0: exact)
    #   contact_loss (ideal 0.0, hc_sr04 0.5): probability that at contact the front hears
    #     nothing (+inf) rather than too close (0)
    # The motion's sizes (fql_sim.motion), each a parameter that overrides the mode's:
    #   turn_deg (grid 45.0, continuous 15.0): one turn, degrees (must divide 360)
    #   forward_cells (grid 1, continuous 1): grid: cells of one forward step
    #   stride_m (grid 0.04, continuous 0.04): continuous: one forward step, m
    #   body_radius_m (grid 0.05, continuous 0.05): continuous: the robot's radius, m
