# Parameters of the CR-6 driver node (cr6_driver/driver). Pass with
#   --ros-args --params-file params/cr6.yaml -p port:=/dev/ttyUSB0
/**/cr6_driver:
  ros__parameters:
    port: /dev/ttyUSB0        # pyserial URL: a device, loop://, socket://host:port, or a pty
    servo_port: ''            # the SSC-32's own port if it has a cable of its own; empty: port
    sonar_port: ''            # the sonar board's own port, likewise; empty: port
    baud: 115200              # both boards (the SSC-32 default is 115200)
    calibration_path: ''      # leg geometry and servo channels (YAML); '': the installed params/cr6_calibration.yaml
    cmd_vel_timeout: 0.5      # s without cmd_vel before the robot stands still
    stride_m: 0.04            # forward step of one push of the tripod gait
    turn_deg: 15.0            # yaw of one push when turning
    lift_m: 0.03              # how high the swinging tripod lifts its feet
    swing: arc                # arc: a swing lifts as it moves (4 phases); lift: it lifts in
                              # place first, crossing thresholds up to lift_m (6 phases;
                              # with lift_m 0.05 a 4 cm strip, docs/results.md)
    phase_ms: 250             # duration of one gait phase (one SSC-32 group move)
    min_range_m: 0.02         # below this a reading is published as -inf (HC-SR04: 2 cm)
    max_range_m: 2.5          # above this a reading is published as +inf
    field_of_view: 0.26       # rad, Range.field_of_view (a 15 degree cone)
