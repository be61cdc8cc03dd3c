from glob import glob

from setuptools import find_packages, setup

package_name = 'sernn_experiment'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.launch.*')),
        ('share/' + package_name + '/config/scenarios', glob('../../../config/scenarios/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='sernn_ros maintainers',
    maintainer_email='maintainers@sernn-ros.dev',
    description='MCAP recording, replay and the closed-loop experiment runner for sernn_ros.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'sernn-experiment = sernn_experiment.cli:main',
            'sernn_recorder = sernn_experiment.recorder_node:main',
            'sernn_replay = sernn_experiment.replay:main',
        ],
    },
)
