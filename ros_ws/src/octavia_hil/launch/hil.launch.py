"""ros2 launch octavia_hil hil.launch.py [clock_mode:=lockstep|realtime] [scenario:=default] [run_dir:=...]

The same graph scripts/run_hil.sh starts, for a machine with a full ROS 2 Jazzy install. The CAN
bridge is given interface/channel arguments (default socketcan vcan0; see the README for vcan).
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, SetEnvironmentVariable
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node

PACKAGE = "octavia_hil"
PARTICIPANTS = ["driver", "clutch", "shift"]


def generate_launch_description() -> LaunchDescription:
    config = os.path.join(get_package_share_directory(PACKAGE), "config", "hil.yaml")
    clock_mode = LaunchConfiguration("clock_mode")
    sim_time = PythonExpression(["'", clock_mode, "' == 'lockstep'"])
    common = {"clock_mode": clock_mode}
    return LaunchDescription([
        DeclareLaunchArgument("clock_mode", default_value="lockstep", description="lockstep (sim time) or realtime"),
        DeclareLaunchArgument("scenario", default_value="default", description="bundled scenario name or YAML path"),
        DeclareLaunchArgument("run_dir", default_value="runs/launch", description="where the monitor writes"),
        DeclareLaunchArgument("can_interface", default_value="socketcan"),
        DeclareLaunchArgument("can_channel", default_value="vcan0"),
        # DDS stays on this machine unless the user already chose otherwise.
        SetEnvironmentVariable("ROS_AUTOMATIC_DISCOVERY_RANGE",
                               os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE") or "LOCALHOST"),
        Node(package=PACKAGE, executable="monitor_node", name="monitor", output="screen",
             parameters=[config, {"run_dir": LaunchConfiguration("run_dir"), "use_sim_time": sim_time}]),
        Node(package=PACKAGE, executable="plant_node", name="plant", output="screen",
             parameters=[config, {**common, "lockstep_participants": PARTICIPANTS}]),
        Node(package=PACKAGE, executable="clutch_node", name="clutch", output="screen",
             parameters=[config, {**common, "use_sim_time": sim_time}]),
        Node(package=PACKAGE, executable="shift_node", name="shift", output="screen",
             parameters=[config, {**common, "use_sim_time": sim_time}]),
        Node(package=PACKAGE, executable="driver_node", name="driver", output="screen",
             parameters=[config, {**common, "scenario": LaunchConfiguration("scenario"), "use_sim_time": sim_time}]),
        Node(package=PACKAGE, executable="can_bridge_node", name="can_bridge", output="screen",
             parameters=[config, {"interface": LaunchConfiguration("can_interface"),
                                  "channel": LaunchConfiguration("can_channel")}]),
    ])
