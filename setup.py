"""ament_python package `nao_walk`: installs with `pip install .` and with `colcon build`."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'nao_walk'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(include=['nao_walk', 'nao_walk.*', 'nao_sim_bridge', 'nao_sim_bridge.*',
                                    'nao_logger', 'nao_logger.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/urdf', glob('urdf/*.urdf')),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml') + glob('config/*.json')),
        ('share/' + PACKAGE + '/config/scenarios', glob('config/scenarios/*.yaml')),
        ('share/' + PACKAGE + '/config/tuned', glob('config/tuned/*.yaml')),
    ],
    install_requires=['setuptools', 'numpy', 'PyYAML', 'msgpack', 'qi'],
    zip_safe=True,
    maintainer='nao_walk developers',
    maintainer_email='nao_walk@example.org',
    description='Dynamic 3D-LIPM walking for the NAO H25 as a ROS 2 node graph in Python.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'nao_model_info = nao_walk.tools.model_info:main',
            'nao_compare = nao_walk.tools.compare:main',
            'sim_bridge = nao_sim_bridge.bridge_node:main',
            'lola_bridge = nao_sim_bridge.lola.bridge_node:main',
            'fake_lola = nao_sim_bridge.lola.fake:main',
            'naoqi_bridge = nao_sim_bridge.naoqi.bridge_node:main',
            'fake_naoqi = nao_sim_bridge.naoqi.fake:main',
            'state_estimator = nao_walk.nodes.state_estimator_node:main',
            'lipm_model = nao_walk.nodes.lipm_model_node:main',
            'walking_engine = nao_walk.nodes.walking_engine_node:main',
            'kinematics = nao_walk.nodes.kinematics_node:main',
            'goal_walker = nao_walk.nodes.goal_walker_node:main',
            'nao_scenario = nao_walk.scenario.cli:main',
            'nao_logger = nao_logger.logger_node:main',
            'nao_bag = nao_logger.bag_cli:main',
            'nao_foxglove = nao_logger.foxglove_live:main',
        ],
    },
)
