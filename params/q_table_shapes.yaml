learner:
  ros__parameters:
    table_format: 2
    q_table: [-140.5597181810253, -137.06347474203582, -57.658495974696294, -65.8720056598252, -45.182672610972396,
      -57.944477323856695, -112.80045360355456, -54.2053086510879, -87.40269977717878, -20.250810211083646,
      -10.96722449838166, 47.14144052190532, -9.828626248805303, -30.69002780612858, 67.703709239417,
      -9.559149815702195, 4.339843316255964, 85.88697379830144, -28.094360741577, -0.4814890389062825,
      76.60686941868346, -19.511064316033348, -17.493831330768348, 84.7035966358484, -11.364476026058911,
      -11.096740131860988, 95.45564484033338, -112.38254079235867, 17.54440920032442, -78.73294722819088,
      -34.80882738340248, -15.486520208565196, -11.15286492043078, -65.66374452922408, -58.965302633527386,
      -23.625373807994304, -47.96446184271094, 70.37420237994762, 2.626675447050336, 132.20740631267702,
      54.03083801032773, 45.60657329039852, 140.22069354427083, 68.57815030416003, 70.82866404104139,
      -16.988925851336273, 87.36282453507802, 4.413390044816959, 44.05221016455134, 92.82284139961091,
      50.86233563062758, 212.02894239016055, 91.34976914028638, 105.51472143843372, -98.67474045844243,
      -27.597153232338393, -57.82540458426788, -41.919467932962185, -19.232862830260114, -41.24475063327027,
      -119.42673869508997, -115.25165739046439, -15.170471056346289, -21.899516041125697, 83.7628269326172,
      9.918011255278664, 57.68440458079049, -0.9965748422938693, 93.11945988389854, 55.78258445114367,
      29.666234935780555, 97.6518492115604, 21.64479721078696, 41.533932587752595, 11.79845431632936,
      172.87159138865223, 103.18515486375624, 89.70828177031437, 235.381233780845, 150.54265534533886,
      150.3899351954275]
    q_table_shape: [27, 3]
    actions: [forward, turn_left, turn_right]
    membership_centres_cm: [0.0, 125.0, 250.0]
    membership_spread: 1500.0
    fusion: fql
    episodes: 1000
    steps: 200000
    seed: 4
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
      seed: 4
      version: 0.1.0
    run: {sonar_memory: true, commit_turns: true, look: true}
    digest: 78dcc87d3a77fa4c39a5d080906bde919ab9e37610dbe0c80b558bb23423e749
