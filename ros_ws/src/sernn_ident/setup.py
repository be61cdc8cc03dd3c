from glob import glob

from setuptools import find_packages, setup

package_name = 'sernn_ident'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.launch.*')),
        ('share/' + package_name + '/config', glob('../../../config/sernn_ident.yaml')),
        ('share/' + package_name + '/config/presets', glob('../../../config/presets/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='sernn_ros maintainers',
    maintainer_email='maintainers@sernn-ros.dev',
    description=(
        'Online black-box identification with a SERNN trained by MRLS (Son 1998, ch. 4-6).'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'sernn_ident = sernn_ident.node:main',
            'sernn-identify = sernn_ident.identify_cli:main',
        ],
    },
)
