"""Every node parameter carries a descriptor: type, description and, where it has one, a range."""

from __future__ import annotations

import time

import pytest
import yaml
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters

from ros_fixtures import PARAMS, driver, wait_for

RANGED = {
    "mock_gen3_driver": {"rate_hz", "fault_silence_after_s", "fault_freeze_after_s", "fault_crash_after_s",
                         "fault_noise_std", "fault_seed"},
    "mock_leap_driver": {"rate_hz", "time_constant_s", "current_limit_ma", "current_per_rad_ma",
                         "fault_silence_after_s", "fault_freeze_after_s", "fault_crash_after_s", "fault_noise_std",
                         "fault_seed"},
    "intention": {"mllm.timeout_s"},
    "sim_world": {"rate_hz", "object_mass", "current_limit_ma"},
    "grasp_dispatch": {"rate_hz", "velocity_scale", "tracking_tolerance", "silence_timeout_s", "approach_distance"},
    "affordance": {"afm_steps", "points", "cloud_wait_s", "table_top_z"},
    "grasp_generation": {"afm_steps", "gfm_steps", "gfm_temperature", "num_grasps", "optimize_iterations", "service_timeout_s",
                         "table_top_z", "table_clearance", "approach_distance", "cloud_wait_s"},
}
SHIPPED = {"intention": "intention.yaml", "sim_world": "twin.yaml", "grasp_dispatch": "grasp_dispatch.yaml",
           "affordance": "planner.yaml", "grasp_generation": "planner.yaml"}


@pytest.mark.parametrize("node", sorted(RANGED))
def test_parameters_have_descriptors(probe, launch, node):
    entry = driver(node)
    if node in SHIPPED:  # the shipped parameter file of that node
        entry["parameters"] = [str(PARAMS.parent / SHIPPED[node])]
    lp = launch([entry], name=node)
    own = _declared(probe, node, RANGED[node])
    assert RANGED[node] <= set(own), f"never declared: {sorted(RANGED[node] - set(own))}"
    descs = probe.call(DescribeParameters, f"/{node}/describe_parameters", DescribeParameters.Request(names=own))
    for d in descs.descriptors:
        assert d.type != ParameterType.PARAMETER_NOT_SET, d.name
        assert len(d.description) > 10, f"{d.name} has no description"
        if d.name in RANGED[node]:
            assert d.floating_point_range or d.integer_range, f"{d.name} should declare its range"
    assert "has no such parameter" not in lp.output(), "a shipped parameter file names a parameter the node lacks"


def _declared(probe, node: str, expected: set[str], timeout: float = 30.0) -> list[str]:
    """The node's own parameters, asked again until `expected` are among them: a node's parameter
    services answer as soon as it exists, possibly before it has declared everything."""
    deadline = time.monotonic() + timeout
    while True:
        names = probe.call(ListParameters, f"/{node}/list_parameters", ListParameters.Request(),
                           timeout=timeout).result.names
        own = [n for n in names if n != "use_sim_time" and not n.startswith("qos_overrides")]
        if expected <= set(own) or time.monotonic() > deadline:
            return own
        time.sleep(0.5)


def test_parameters_are_read_only_at_run_time(probe, launch):
    launch([driver("mock_leap_driver")])
    value = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=0.2)
    req = SetParameters.Request(parameters=[Parameter(name="time_constant_s", value=value)])
    res = probe.call(SetParameters, "/mock_leap_driver/set_parameters", req, timeout=30)
    assert not res.results[0].successful and "read-only" in res.results[0].reason


@pytest.mark.parametrize("node, name, value", [("mock_leap_driver", "time_constant_s", -1.0),
                                                ("mock_gen3_driver", "rate_hz", 5000.0)])
def test_out_of_range_values_stop_the_node_with_a_clear_error(launch, node, name, value):
    lp = launch([driver(node, **{name: value})], name=f"bad_{node}")
    assert lp.proc.wait(timeout=30) != 0
    out = lp.output()
    assert "fatal:" in out and name in out and "died unexpectedly" in out


def test_a_parameter_the_node_lacks_is_named_with_the_nearest_it_has(launch):
    """ROS ignores a mistyped parameter silently; the node names it (the shared robot file's keys excepted)."""
    lp = launch([driver("mock_leap_driver", time_constnt_s=0.2, table_top_z=0.1)])
    wait_for(lambda: "has no such parameter" in lp.output(), 30, "the unknown-parameter warning")
    out = lp.output()
    assert "'time_constnt_s' was given, but mock_leap_driver has no such parameter" in out
    assert "did you mean 'time_constant_s'?" in out
    assert "'table_top_z'" not in out  # robot.yaml's keys reach every node that reads any of them


def test_the_shared_robot_file_reaches_the_nodes_through_its_wildcard(probe, launch, tmp_path):
    robot = yaml.safe_load((PARAMS.parent / "robot.yaml").read_text())
    robot["/**"]["ros__parameters"]["base_pose"] = [-0.6, 0.1, 0.0, 0.0, 0.0, 0.5]
    moved = tmp_path / "robot.yaml"
    moved.write_text(yaml.safe_dump(robot))
    entry = driver("grasp_dispatch")
    entry["parameters"] = [str(moved), str(PARAMS.parent / "grasp_dispatch.yaml")]
    launch([entry], name="grasp_dispatch")
    req = GetParameters.Request(names=["base_pose", "approach_distance"])
    res = probe.call(GetParameters, "/grasp_dispatch/get_parameters", req, timeout=30)
    assert list(res.values[0].double_array_value) == [-0.6, 0.1, 0.0, 0.0, 0.0, 0.5]
    assert res.values[1].double_value == pytest.approx(0.10)
