"""A Ray address is checked, and its head reached, in seconds: no real cluster is started here."""

import pytest

from prednbv.experiments.cluster import ClusterError, check_ray_address, host_port


def test_addresses_split_into_host_and_port():
    assert host_port("10.0.0.5:6379") == ("10.0.0.5", 6379)
    assert host_port("ray://head.example:10002") == ("head.example", 10002)
    assert host_port("ray://head.example") == ("head.example", 10001)
    assert host_port("[::1]:6379") == ("::1", 6379)
    for bad in ("garbage", "host:0", "host:65536", ":6379", "host:", "host:abc", "ray://", "http://host:80"):
        with pytest.raises(ClusterError, match="is not a Ray address"):
            host_port(bad)


def test_a_head_that_does_not_answer_is_refused_within_the_timeout(monkeypatch):
    import socket

    asked = []

    def silent(address, timeout):  # what a host that drops the packets does, after ``timeout`` seconds
        asked.append((address, timeout))
        raise TimeoutError("timed out")

    monkeypatch.setattr(socket, "create_connection", silent)
    with pytest.raises(ClusterError, match=r"no Ray cluster answers at head:6379 \(timed out\); start a cluster"):
        check_ray_address("head:6379", timeout=0.3)
    assert asked == [(("head", 6379), 0.3)]


def test_no_address_is_a_local_instance():
    assert check_ray_address(None) is None


def test_auto_with_no_cluster_on_this_machine_is_refused(monkeypatch):
    # Ray's own lookup, told that nothing runs here (a test beside this one may have started a local instance)
    from ray._private import services

    def none_running(address):
        raise ConnectionError("Could not find any running Ray instance")

    monkeypatch.setattr(services, "canonicalize_bootstrap_address", none_running)
    with pytest.raises(ClusterError, match="--address auto: no Ray cluster is running on this machine; start"):
        check_ray_address("auto")
