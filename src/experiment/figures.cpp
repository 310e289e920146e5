// figures (being written).
