from setuptools import find_packages, setup

package_name = 'cr6_driver'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        # A link to the repo's params/, where users edit it; the install carries a copy.
        ('share/' + package_name + '/params', ['params/cr6_calibration.yaml']),
        ('share/' + package_name + '/firmware/sonar_board',
         ['firmware/sonar_board/sonar_board.ino', 'firmware/sonar_board/sonar_line.h']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='FQL hexapod maintainers',
    maintainer_email='maintainers@fql-hexapod.org',
    description='CR-6 hexapod driver: SSC-32, tripod gait, sonar protocol, odometry.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'driver = cr6_driver.driver_node:main',
        ],
    },
)
