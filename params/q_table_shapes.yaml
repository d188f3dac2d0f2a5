learner:
  ros__parameters:
    table_format: 2
    q_table: [21.026520632262617, 88.1595176878703, 26.57431545259902, -3.576964791324468, 76.62582088200568,
      19.224964864300492, 14.111032180754385, 63.379412758604445, 1.4008313543846516, 101.3881880983376,
      6.478793740459681, 2.9446694400421287, 104.47542909603851, 5.993362688882391, 3.686947409757647,
      117.23773567324965, 5.389494726129603, 14.253911429092422, 2.470630677117388, 71.03549074621473,
      2.4793774611077413, 130.09112288756606, 2.2116999001517197, 5.131909985511999, 119.72897627794997,
      10.307027776128798, 39.20619401278494, 47.89104821662427, 139.54060102046975, 37.207632617623084,
      -6.735617749736807, 134.4990024230914, 12.49673975657001, 15.528460746050378, 128.50564171157927,
      6.735874402157234, 191.25954729091956, 49.9084671363801, 64.99051290066309, 217.32612788168976,
      55.10445308860753, 101.4685501387523, 213.71017689430965, 103.32827185109537, 78.75647031257624,
      195.34428895418785, 40.5730630384691, 35.52079467741686, 231.6994168114232, 74.42060864154848, 76.53788193500789,
      230.30564565494143, 146.98762780251525, 165.67144708172373, 105.21695216987166, 160.98762037510366,
      89.93971102761192, 29.109951573696513, 36.90960316853936, 100.41804107062916, 36.740553318156756,
      36.48448040114968, 124.13850554991916, 212.71641987149772, 82.04354042092392, 51.437310765224694,
      214.559001091582, 92.2886562649102, 78.290717038773, 144.75703687996136, 187.446372373778, 119.05032076701517,
      216.0953107889583, 134.00875608700386, 105.51758499017744, 237.53452815884893, 126.90397230408587,
      125.65995272853976, 163.3991605019798, 195.42006792015582, 166.51899995576142]
    q_table_shape: [27, 3]
    actions: [forward, turn_left, turn_right]
    membership_centres_cm: [0.0, 125.0, 250.0]
    membership_spread: 1500.0
    fusion: fql
    episodes: 1000
    steps: 200000
    seed: 5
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
      sonar_memory: true
      memory_keep_m: 1.0
      memory_keep_scans: 100
      memory_sector_deg: 45.0
      memory_front_sector_deg: 15.0
      memory_block_m: 0.12
      memory_path_m: 0.45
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
      seed: 5
      version: 0.1.0
    run: {sonar_memory: true, commit_turns: true, look: true}
    digest: e11303af91430fa590e9f874fa85d05e1f0597070b4a55f7991c826bbd720916
