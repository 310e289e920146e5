// compare (being written).
