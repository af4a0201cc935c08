"""Post-processing of a solved plate: nonlocal gradients (``gradient``), stress resultants and strain energy
densities (``resultants``), and the fracture parameters by the equivalent domain integral (``fracture``)."""
