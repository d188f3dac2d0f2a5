import glob

from setuptools import find_packages, setup

package_name = 'fql_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/rviz', ['rviz/fql_sim.rviz']),
        ('share/' + package_name + '/params', ['params/sim.yaml']),  # a link to the repo's
        ('share/' + package_name + '/maps', sorted(glob.glob('maps/*'))),  # fql_sim.example_maps
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='FQL hexapod maintainers',
    maintainer_email='maintainers@fql-hexapod.org',
    description='Grid world with a particle robot and three sonars, and the sim node.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'sim = fql_sim.sim_node:main',
            'live_view = fql_sim.live_view:main',
            'emulator = fql_sim.emulator:main',
            'sonar_stats = fql_sim.sonar_stats:main',
            'edge_reach = fql_sim.edge_reach:main',
            'beam_width = fql_sim.beam_width:main',
            'plane_limit = fql_sim.plane_limit:main',
        ],
    },
)
