"""`sugar types`: the supported message types with their ROS names."""

from __future__ import annotations

import json

from sugarcoat.cli.app import app
from typer.testing import CliRunner

runner = CliRunner()


def test_types_table_and_json() -> None:
    table = runner.invoke(app, ["types"])
    assert table.exit_code == 0
    for name, ros in [("Float32", "std_msgs/msg/Float32"), ("Odometry", "nav_msgs/msg/Odometry"),
                      ("Twist", "geometry_msgs/msg/Twist")]:
        assert name in table.stdout and ros in table.stdout
    rows = json.loads(runner.invoke(app, ["types", "--format", "json"]).stdout)
    by_name = {r["name"]: r["ros_type"] for r in rows}
    assert by_name["LaserScan"] == "sensor_msgs/msg/LaserScan"
    assert by_name["String"] == "std_msgs/msg/String"
    assert runner.invoke(app, ["types", "--format", "yaml"]).exit_code == 2
