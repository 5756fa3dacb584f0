"""SIGTERM and SIGINT while the app runs: noted by the handler (nothing else), handlers restored, exit statuses."""

import os
import signal

from app.signals import STOP_SIGNALS, StopRequest, exit_status


def test_the_handler_notes_the_first_signal_only_and_the_previous_handlers_come_back():
    before = {number: signal.getsignal(number) for number in STOP_SIGNALS}
    stop = StopRequest()
    assert not stop.requested()
    with stop.installed():
        os.kill(os.getpid(), signal.SIGTERM)  # would end the test run without the handler
        os.kill(os.getpid(), signal.SIGINT)  # would raise KeyboardInterrupt
        assert stop.requested() and stop.signal_number == signal.SIGTERM
    assert stop.reason == "signal SIGTERM"
    assert {number: signal.getsignal(number) for number in STOP_SIGNALS} == before


def test_the_exit_status_is_128_plus_the_signal_number():
    assert exit_status(None) == 0
    assert exit_status(signal.SIGTERM) == 143 and exit_status(signal.SIGINT) == 130
