// report (being written).
