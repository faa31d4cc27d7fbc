"""Placing labels on screen (dapf.labels): coinciding points get labels that overlap neither each
other nor any key point, whatever the order; sizes follow the text and its scale."""

import itertools

import numpy as np
import pytest

from dapf.labels import KEY_RADIUS, box_distance, boxes_overlap, label_size, place_labels


def assert_clear(boxes, keys, fixed=()):
    for a, b in itertools.combinations([*boxes, *fixed], 2):
        assert not boxes_overlap(a, b), (a, b)
    for box in boxes:
        for k in keys:
            assert box_distance(box, k) > KEY_RADIUS, (box, k)


@pytest.mark.parametrize("preferred", [None, [0, 0, 0, 0, 0], [3, 2, 1, 0, 3]])
def test_labels_of_coinciding_points_overlap_nothing(preferred):
    p = (400.0, 300.0)
    points = [p, p, p, (401.0, 300.0), (400.0, 302.0)]  # a minimum's spill and the goal's at one node, ...
    texts = ["spill 1", "goal's spill 1", "minimum 1", "goal's minimum 1", "stuck: no lower neighbour"]
    sizes = [label_size(t, 1.2) for t in texts]
    keys = [(420.0, 300.0), (380.0, 290.0), (400.0, 330.0)]  # markers next to them
    fixed = [(390.0, 240.0, 430.0, 262.0)]  # the start's label, say
    boxes = place_labels(points, sizes, keys, fixed, preferred)
    assert len(boxes) == len(points)
    assert_clear(boxes, [*keys, *points], fixed)
    for box, size in zip(boxes, sizes):
        assert np.allclose((box[2] - box[0], box[3] - box[1]), size)
    # Each stays near its point: within a few label heights.
    for box, point in zip(boxes, points):
        assert box_distance(box, point) < 6 * sizes[0][1]


def test_a_label_keeps_its_place_when_a_later_one_comes():
    p = (100.0, 100.0)
    first = place_labels([p], [label_size("minimum 1", 1.0)])
    both = place_labels([p, p], [label_size("minimum 1", 1.0), label_size("spill 1", 1.0)])
    assert both[0] == first[0] and not boxes_overlap(both[0], both[1])


def test_sizes_grow_with_the_text_and_its_scale():
    w, h = label_size("spill 1", 1.0)
    assert label_size("goal's spill 1", 1.0)[0] > w and label_size("spill 1", 1.6) == pytest.approx((1.6 * w, 1.6 * h))
    assert 9.0 < h < 24.0  # viser's 12 px em, padded
