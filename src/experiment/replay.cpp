// replay (being written).
