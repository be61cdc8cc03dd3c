from glob import glob

from setuptools import find_packages, setup

package_name = 'loq_controller'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.launch.*')),
        ('share/' + package_name + '/config', glob('../../../config/loq_controller.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='sernn_ros maintainers',
    maintainer_email='maintainers@sernn-ros.dev',
    description=(
        'Self-tuning linearly observed quadratic (LOQ) controller from SERNN '
        'weights (Son 1998, ch. 7).'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'loq_controller = loq_controller.node:main',
        ],
    },
)
