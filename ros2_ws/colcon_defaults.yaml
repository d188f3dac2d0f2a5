# env.sh points COLCON_DEFAULTS_FILE here, so a plain `colcon build` in ros2_ws/
# finds the packages in ../src.
build:
  base-paths: [../src]
  symlink-install: true
list:
  base-paths: [../src]
test:
  base-paths: [../src]
