from glob import glob

from setuptools import find_packages, setup

package_name = 'puma_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.launch.*')),
        ('share/' + package_name + '/config', glob('../../../config/puma_sim.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='sernn_ros maintainers',
    maintainer_email='maintainers@sernn-ros.dev',
    description=(
        'Simulated PUMA arm (Pinocchio dynamics) taking joint torques, '
        'publishing noisy joint velocities.'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'puma_sim = puma_sim.node:main',
            'puma-sim-bench = puma_sim.bench:main',
        ],
    },
)
