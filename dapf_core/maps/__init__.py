"""Occupancy-grid maps: readers (ros, movingai, image), exact polygonisation, generated families."""
