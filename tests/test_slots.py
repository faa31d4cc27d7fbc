"""FairSlots: a released slot goes to the longest waiter, and an owner already planning lets others by."""

from __future__ import annotations

import threading
import time

from dapf.slots import FairSlots


def _queued(slots: FairSlots, n: int) -> None:
    deadline = time.time() + 10
    while time.time() < deadline and len(slots._queue) < n:
        time.sleep(0.005)
    assert len(slots._queue) == n


def test_the_releasing_owner_cannot_barge_ahead_of_a_waiter():
    slots = FairSlots(1)
    order: list[str] = []
    release = threading.Event()

    def other():
        with slots.slot("B"):
            order.append("B")

    def first():
        with slots.slot("A"):
            release.wait(10)
        with slots.slot("A"):  # straight back for its next plan
            order.append("A again")

    a = threading.Thread(target=first)
    a.start()
    _queued(slots, 0)
    b = threading.Thread(target=other)
    b.start()
    _queued(slots, 1)
    release.set()
    a.join(10)
    b.join(10)
    assert order == ["B", "A again"]


def test_an_owner_holding_a_slot_lets_a_later_waiter_take_the_next_free_one_and_never_takes_all():
    slots = FairSlots(2)
    order: list[str] = []
    hold_a, hold_c = threading.Event(), threading.Event()

    def run(owner: str, label: str, until: threading.Event | None = None):
        with slots.slot(owner):
            order.append(label)
            if until is not None:
                until.wait(10)

    threads = [threading.Thread(target=run, args=("A", "A1", hold_a)), threading.Thread(target=run, args=("C", "C1", hold_c))]
    for t in threads:
        t.start()
    deadline = time.time() + 10
    while time.time() < deadline and len(order) < 2:
        time.sleep(0.005)
    a2 = threading.Thread(target=run, args=("A", "A2"))  # A's replay while its re-plan runs: queued first
    a2.start()
    _queued(slots, 1)
    b = threading.Thread(target=run, args=("B", "B1"))
    b.start()
    _queued(slots, 2)
    hold_c.set()  # one slot frees: B gets it although A2 came first, A already has one
    b.join(10)
    assert order[2] == "B1" and a2.is_alive()  # A never holds both slots: A2 waits for A1
    hold_a.set()
    a2.join(10)
    assert order == ["A1", "C1", "B1", "A2"] or order == ["C1", "A1", "B1", "A2"]
    assert slots.waits == 2
