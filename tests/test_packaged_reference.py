"""packaged_reference: cached answers stay those of the path and working folder asked about."""

from __future__ import annotations

from smc_mm.resources import packaged_reference, packaged_urdf


def test_relative_path_follows_the_working_folder(tmp_path, monkeypatch):
    """The same relative name asked from two folders gives each folder's absolute file."""
    for sub in ("a", "b"):
        (tmp_path / sub).mkdir()
        (tmp_path / sub / "robot.urdf").write_text("<robot/>", "utf-8")
    answers = []
    for sub in ("a", "b", "a"):
        monkeypatch.chdir(tmp_path / sub)
        answers.append(packaged_reference("robot.urdf"))
    assert answers == [str((tmp_path / s / "robot.urdf").resolve()) for s in ("a", "b", "a")]


def test_packaged_file_as_str_or_path():
    """A packaged URDF is named by its package:// reference however it is passed."""
    p = packaged_urdf("mm2link.urdf")
    assert (
        packaged_reference(p)
        == packaged_reference(str(p))
        == ("package://smc_mm/urdf/mm2link.urdf")
    )
