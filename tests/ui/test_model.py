"""What the dashboard reads of a system file (sugarcoat.ui.model): no ROS, pure parsing."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from sugarcoat.ui.model import describe_system

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "systems" / "threshold_alerts.yaml"


def test_a_failed_description_is_not_kept_and_an_edited_file_is_read_again(tmp_path: Path) -> None:
    f = tmp_path / "sys.yaml"
    missing = describe_system(str(f))                       # not written yet
    assert missing["error"] and not missing["components"]
    f.write_text("version: 1\ncomponents: [\n")             # written, broken
    assert describe_system(str(f))["error"]
    shutil.copyfile(EXAMPLE, f)                             # valid: read again, not the old error
    good = describe_system(str(f))
    assert good["error"] == "" and good["components"] and good["topics"]
    assert describe_system(str(f)) is good                  # unchanged file: the kept one
    f.write_text(f.read_text() + "\n# edited\n")
    st = f.stat()
    os.utime(f, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000))
    again = describe_system(str(f))
    assert again is not good and again["components"] == good["components"]


def test_no_path_is_an_error_not_a_crash() -> None:
    assert describe_system("")["error"] == "the launcher reports no system file"
