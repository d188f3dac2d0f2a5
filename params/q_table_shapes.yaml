learner:
  ros__parameters:
    table_format: 2
    q_table: [-27.40006023884645, -5.75317973224454, 65.77974816693104, -16.325966910366724, 0.9068707534252972,
      86.82171925463851, -7.699833561406093, 9.848694570808188, 96.31570064441546, -10.274302260401479,
      9.364169053317983, 78.22370357539465, 27.316129566108252, 21.17845662469205, 101.84965761996101,
      -7.905322130115289, 13.155310448541487, 122.71596022711849, -22.61253700834039, 76.78071150121116,
      1.87108879381549, -15.123278545109129, 94.64705795825535, 24.82864636541047, 32.85906432535007,
      54.93157828326893, 102.30171626474797, -18.5105026558985, 2.447450101657148, 67.7188703808346, -25.441511513612426,
      1.7452160182145537, 92.09645039246516, 5.9399003581365974, 2.8853574254466734, 86.65116182825419,
      10.751997580087073, 101.7895487970242, 23.764660949691848, 186.89979181385232, 75.62414950032834,
      95.2555316086729, 204.8677507024461, 130.83129311858173, 136.15810770695575, 15.42710735840527,
      92.5747318156208, 1.815805237154132, 189.36682425887616, 96.29513721194303, 77.14028258485729, 231.8757943941505,
      151.49841323708438, 139.16074892876603, -15.446039957775389, 63.89369731838598, -34.352432961067976,
      -32.98051437280233, -1.026255503673241, 100.64326570363544, -30.059618013341105, -19.407659030771807,
      96.5180877414085, 9.695215753906576, 117.73473306772506, 7.248232579760785, 214.51609797594114,
      81.20192850904056, 119.71641120475269, 209.34374659594818, 120.4346443466411, 109.85466226188612,
      59.75214685482054, 159.70209477021754, 50.895009206868025, 232.07057691916003, 163.42242686917078,
      151.20643689476725, 263.22557092127465, 159.18485567262158, 163.87723905376367]
    q_table_shape: [27, 3]
    actions: [forward, turn_left, turn_right]
    membership_centres_cm: [0.0, 125.0, 250.0]
    membership_spread: 1500.0
    fusion: fql
    episodes: 1000
    steps: 200000
    seed: 7
    recipe:
      cone_deg: 30.0
      cone_rays: 9
      specular_deg: 30.0
      edge_m: 0.03
      min_range_m: 0.02
      max_range_m: 4.0
      noise_m: 0.01
      dropout: 0.02
      crosstalk: 0.01
      quantum_m: 0.01
      contact_loss: 0.5
      motion: continuous
      turn_deg: 15.0
      forward_cells: 1
      stride_m: 0.04
      body_radius_m: 0.05
      map_family: indoor
      clusters: 8
      cluster_radius: 3.0
      density: 0.7
      new_map_on_reset: true
      odom_stride_sd: 0.05
      odom_turn_sd_deg: 2.0
      odom_slip_m: 0.005
      sonar_preset: hc_sr04
      world: shapes
      echo_plane_deg: 20.0
      echo_beam_deg: 20.0
      echo_edge_m: 0.5
      echo_cylinder_m: 2.3
      sonar_box: true
      calibration_path: ''
      box_plane_deg: [18.0, 30.0]
      box_edge_m: [0.0, 1.0]
      box_cylinder_m: [1.6, 2.5]
      box_beam_deg: [10.0, 25.0]
      box_dropout: [0.0, 0.1]
      box_contact_loss: [0.0, 1.0]
      sonar_hold_scans: 3
      sonar_hold_below_m: 1.0
      sonar_contact_below_m: 0.1
      sonar_memory: false
      memory_keep_m: 1.0
      memory_keep_scans: 100
      memory_sector_deg: 45.0
      memory_front_sector_deg: 15.0
      memory_block_m: 0.12
      memory_beam_deg: 15.0
      memory_below_m: 1.0
      memory_clear_margin_m: 0.05
      fusion: fql
      clock: episode
      alpha0: 0.05
      epsilon0: 0.02
      gamma: 0.95
      active_threshold: 0.001
      fuzzy_reward: true
      collision_penalty: -1000.0
      turn_cost: 10.0
      new_cell_reward: 10.0
      steps_per_episode: 200
      seed: 7
      version: 0.1.0
    run: {sonar_memory: true, commit_turns: true, look: true}
    digest: 33086b229b4800386bd97575713ffd9437e0166da53076ddc6fce9340ee557cb
