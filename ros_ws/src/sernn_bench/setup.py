from setuptools import find_packages, setup

package_name = 'sernn_bench'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='sernn_ros maintainers',
    maintainer_email='maintainers@sernn-ros.dev',
    description='Benchmarks of the identification cores (chapter 6, suite, learners, timing).',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'sernn-bench = sernn_bench.bench:main',
        ],
    },
)
