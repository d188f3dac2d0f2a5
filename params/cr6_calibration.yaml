# CR-6 hexapod calibration: leg geometry and the servo behind every joint.
# Body frame: x forward, y left, z up, metres; angles in degrees, yaw counter-clockwise.
# Fit your robot: measure the segments, then for each joint find the pulse (us) at which
# the joint sits at 0 degrees (coxa straight out along mount_yaw, femur horizontal,
# tibia straight down from the femur is -90 degrees), and whether a bigger pulse turns it
# the positive way (direction 1) or the other (-1). A tibia's 0 (in line with the femur)
# lies at the end of its servo's travel, hence zero_us 2500 / 500 there; pulses must stay
# within 500-2500 us in every pose the gait uses, and the tests check that they do.
geometry:
  coxa_m: 0.03       # coxa pivot to femur pivot
  femur_m: 0.08      # femur pivot to tibia pivot
  tibia_m: 0.12      # tibia pivot to foot tip
  stand_height_m: 0.09   # body above the ground when standing
  stand_reach_m: 0.12    # foot distance from its coxa pivot, horizontally, when standing
us_per_degree: 11.11     # SSC-32: 2000 us over 180 degrees
legs:                    # mount position (m) and yaw (deg) of each coxa pivot
  left_front:   {x: 0.08,  y: 0.06,  yaw: 45.0}
  left_middle:  {x: 0.0,   y: 0.08,  yaw: 90.0}
  left_rear:    {x: -0.08, y: 0.06,  yaw: 135.0}
  right_front:  {x: 0.08,  y: -0.06, yaw: -45.0}
  right_middle: {x: 0.0,   y: -0.08, yaw: -90.0}
  right_rear:   {x: -0.08, y: -0.06, yaw: -135.0}
sonar_mounts:            # each HC-SR04 on the body: position (m) and facing (deg); estimates
  left:  {x: 0.07, y: 0.05, yaw: 45.0}   # from the CR-6's photos: measure yours
  front: {x: 0.10, y: 0.0,  yaw: 0.0}
  right: {x: 0.07, y: -0.05, yaw: -45.0}
joints:                  # SSC-32 channel, pulse at 0 degrees, direction, limits (deg)
  left_front:   {coxa: {channel: 0,  zero_us: 1500, direction: 1, min: -60, max: 60},
                 femur: {channel: 1, zero_us: 1500, direction: 1, min: -80, max: 80},
                 tibia: {channel: 2, zero_us: 2500, direction: 1, min: -150, max: -20}}
  left_middle:  {coxa: {channel: 4,  zero_us: 1500, direction: 1, min: -60, max: 60},
                 femur: {channel: 5, zero_us: 1500, direction: 1, min: -80, max: 80},
                 tibia: {channel: 6, zero_us: 2500, direction: 1, min: -150, max: -20}}
  left_rear:    {coxa: {channel: 8,  zero_us: 1500, direction: 1, min: -60, max: 60},
                 femur: {channel: 9, zero_us: 1500, direction: 1, min: -80, max: 80},
                 tibia: {channel: 10, zero_us: 2500, direction: 1, min: -150, max: -20}}
  right_front:  {coxa: {channel: 16, zero_us: 1500, direction: -1, min: -60, max: 60},
                 femur: {channel: 17, zero_us: 1500, direction: -1, min: -80, max: 80},
                 tibia: {channel: 18, zero_us: 500, direction: -1, min: -150, max: -20}}
  right_middle: {coxa: {channel: 20, zero_us: 1500, direction: -1, min: -60, max: 60},
                 femur: {channel: 21, zero_us: 1500, direction: -1, min: -80, max: 80},
                 tibia: {channel: 22, zero_us: 500, direction: -1, min: -150, max: -20}}
  right_rear:   {coxa: {channel: 24, zero_us: 1500, direction: -1, min: -60, max: 60},
                 femur: {channel: 25, zero_us: 1500, direction: -1, min: -80, max: 80},
                 tibia: {channel: 26, zero_us: 500, direction: -1, min: -150, max: -20}}
physics:                 # the MuJoCo model's numbers that the geometry does not hold
                         # (fql_sim.mujoco_model); each an estimate or a source's
  body_kg: 1.2           # estimate: frame, SSC-32, battery; about 2 kg in all with the legs
  coxa_kg: 0.06          # estimate: a standard servo (MG996R datasheet: 55 g) and bracket
  femur_kg: 0.07         # estimate: a servo and the femur's plates
  tibia_kg: 0.04         # estimate: the tibia's tube and foot
  leg_radius_m: 0.01     # the capsules (fql_sim.body's LEG_RADIUS_M, an estimate)
  foot_radius_m: 0.006   # 12 mm sphere feet, as jethexa_rl_lab's MuJoCo hexapod has them
  body_half_height_m: 0.02  # estimate: the body plates and boards, 4 cm deep
  servo_torque_nm: 1.08  # MG996R datasheet: 11 kg cm stall at 6 V (9.4 at 4.8 V)
  servo_speed_dps: 428.0 # MG996R datasheet: 0.14 s per 60 degrees at 6 V (0.17 at 4.8 V)
  servo_kp: 20.0         # N m per rad: stall torque reached 3 degrees off target (estimate)
  joint_damping: 0.2     # N m s per rad, estimate (jethexa_rl_lab: 4 for a 2.6 kg robot)
  armature: 0.002        # kg m2 at each joint: the servo's gearing, estimate
  foot_friction: 0.9     # rubber feet on a hard floor, estimate (jethexa_rl_lab: 0.95)
  sonar_z_m: 0.01        # the sonars above the coxa plane: 10 cm above the floor standing (estimate)
  timestep_s: 0.002      # as jethexa_rl_lab, with the implicitfast integrator
