from setuptools import find_packages, setup

package_name = 'fql_policy'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        # Links to the repo's params/, where users edit them; the install carries copies.
        ('share/' + package_name + '/params',
         ['params/' + f for f in ('q_table.yaml', 'q_table_paper.yaml', 'q_table_shapes.yaml',
                                  'learner.yaml', 'train_robot.yaml')]),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='FQL hexapod maintainers',
    maintainer_email='maintainers@fql-hexapod.org',
    description='Fuzzy Q-learning agent, Q-table files, learner node, train and evaluate.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'train = fql_policy.train:main',
            'evaluate = fql_policy.evaluate:main',
            'experiments = fql_policy.experiments:main',
            'learner = fql_policy.learner_node:main',
            'table_search = fql_policy.table_search:main',
            'train_batch = fql_policy.train_batch:main',
        ],
    },
)
