learner:
  ros__parameters:
    table_format: 2
    q_table: [-38.98384540693942, -15.421686365590208, 56.203802622087245, -24.25809489563351, -0.8599678294484786,
      72.87180768387994, -20.39731168942915, 9.13265809987033, 111.64271046893656, 4.676041478603944,
      -1.9002285332192659, 51.02369004377886, -9.804079191570219, 10.738454978203533, 101.8738071340321,
      2.6492791350332596, 19.286690587333506, 111.5685379587209, 10.540214717822455, 14.181031996749347,
      90.72547320927215, 37.14208681909317, 38.2684447491931, 100.65687960207701, 84.58726256492385, 100.01336063396663,
      118.92066548951588, -22.6162740280931, 0.5774663662650031, 53.34367775557573, -28.70997928753635,
      41.1742048268722, 3.7523796073557096, -2.2771259651274858, -4.081046141410703, 34.007021622029754,
      3.2854122238088577, 34.69717888666265, 13.037939386842819, 154.12995100366433, 103.58606323451603,
      89.59236893824362, 161.30104354348632, 90.88826120598341, 101.08487132448725, -11.129778456637812,
      76.16904483980007, 6.025793475378967, 173.8376583425819, 61.27734571517778, 80.1935946226729, 189.34774635917924,
      135.6677992292481, 156.13382194435846, -27.313749787220527, 48.092822734808486, -10.023406458433149,
      -7.276070691097659, 1.1137372783426467, 42.15565740901833, -0.09764581149950358, 47.492854181282574,
      15.298156149415236, 4.392083215960382, 85.123671370964, 7.029100743319936, 159.25493354161148, 78.43991228514116,
      56.972635807255536, 53.36655988313087, 136.27360119231213, 57.71071129559582, 52.36510028291039,
      125.6222521406374, 19.791794701413515, 86.12028913149332, 124.02906640230009, 79.76243343095187,
      211.44208386545282, 125.39762564661352, 125.14344515441914]
    q_table_shape: [27, 3]
    actions: [forward, turn_left, turn_right]
    membership_centres_cm: [0.0, 125.0, 250.0]
    membership_spread: 1500.0
    fusion: fql
    episodes: 1000
    steps: 200000
    seed: 0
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
      sonar_box_path: ''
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
      memory_path_m: 0.0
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
      seed: 0
      version: 0.1.0
    run: {sonar_memory: true, commit_turns: true, look: true}
    digest: 6e5768e63a76fde17bb95124cd3f0eaba5afdb5a98f678ead0b50e483291fb16
