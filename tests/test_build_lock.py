"""The model build lock: one process builds a robot's library, the others wait and load it."""
import threading
import time

from freeflyer.model import codegen


def test_build_lock_excludes_a_second_holder(tmp_path, monkeypatch):
    """While one holder has the lock of a library, a second one (its own descriptor, as another
    process would have) waits; it enters as soon as the first leaves."""
    monkeypatch.setenv("FREEFLYER_CACHE_DIR", str(tmp_path))
    events = []

    def second():
        with codegen.build_lock("ff_robot", "key"):
            events.append(("second in", time.monotonic()))

    with codegen.build_lock("ff_robot", "key"):
        t = threading.Thread(target=second)
        t.start()
        time.sleep(0.5)  # time for the second holder to reach the lock and wait there
        released = time.monotonic()
        events.append(("first out", released))
    t.join(5)
    assert [e[0] for e in events] == ["first out", "second in"]
    assert events[1][1] >= released


def test_build_lock_of_another_library_does_not_wait(tmp_path, monkeypatch):
    monkeypatch.setenv("FREEFLYER_CACHE_DIR", str(tmp_path))
    done = threading.Event()

    def other():
        with codegen.build_lock("ff_robot", "other key"):
            done.set()

    with codegen.build_lock("ff_robot", "key"):
        t = threading.Thread(target=other)
        t.start()
        assert done.wait(5), "a lock of a different library blocked"
    t.join(5)


def test_build_lock_without_a_writable_cache_does_not_block(tmp_path, monkeypatch):
    """A cache folder under a file (nothing can be created there): the build goes on unlocked."""
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("FREEFLYER_CACHE_DIR", str(blocker / "cache"))
    with codegen.build_lock("ff_robot", "key"):
        pass
