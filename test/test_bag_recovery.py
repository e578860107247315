"""A bag whose recording was never closed (no metadata.yaml, its last chunk cut short) is refused with the way out,
and `recover_bag` copies its complete messages, byte for byte, into a new bag that reads."""

from __future__ import annotations

import pytest

from afforddex_core.perception.bag_recovery import recover_bag
from afforddex_core.perception.bags import BagError, read_frames, read_messages
from afforddex_core.perception.demo_bag import make_demo_bag


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    return make_demo_bag(tmp_path_factory.mktemp("bags") / "demo")


def _killed(demo, tmp_path, fraction: float):
    """The demo bag as a killed recorder leaves it: no metadata.yaml, the file cut at `fraction`."""
    data = next(demo.glob("*.mcap")).read_bytes()
    bag = tmp_path / "killed"
    bag.mkdir()
    (bag / "killed.mcap").write_bytes(data[: int(len(data) * fraction)])
    return bag


def test_a_cut_off_recording_is_refused_with_the_way_out_and_recovers(demo, tmp_path):
    bag = _killed(demo, tmp_path, 0.7)
    with pytest.raises(BagError, match="never closed: `afforddex recover-bag"):
        list(read_messages(bag))
    result = recover_bag(bag, tmp_path / "recovered")
    assert "ends inside a record" in result.cut_short and not result.skipped
    original = list(read_messages(demo))
    recovered = list(read_messages(tmp_path / "recovered"))
    assert 0 < len(recovered) < len(original) and result.total == len(recovered)
    assert set(recovered) <= set(original)  # the same topics, types, times and bytes
    assert len(read_frames(tmp_path / "recovered")) >= 1  # depth frames with their info and pose
    assert (bag / "killed.mcap").is_file()  # the source is left as it is


def test_a_whole_bag_recovers_every_message(demo, tmp_path):
    result = recover_bag(demo, tmp_path / "copy")
    assert result.cut_short == ""
    assert list(read_messages(tmp_path / "copy")) == list(read_messages(demo))


def test_what_cannot_be_recovered_is_refused_and_leaves_nothing(demo, tmp_path):
    (tmp_path / "junk.mcap").write_bytes(b"not an mcap file")
    with pytest.raises(BagError, match="no readable MCAP records"):
        recover_bag(tmp_path / "junk.mcap", tmp_path / "out")
    assert not (tmp_path / "out").exists()
    with pytest.raises(BagError, match="exists"):
        recover_bag(demo, demo)
    with pytest.raises(BagError, match="does not exist"):
        recover_bag(tmp_path / "nothing", tmp_path / "out")
    with pytest.raises(BagError, match="there is no folder"):
        recover_bag(demo, tmp_path / "no" / "out")
