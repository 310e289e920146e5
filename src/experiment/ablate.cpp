// ablate (being written).
