# A robot of 1000 kg: no ride height lets the sand carry it (no steady state).
name: heavy
mass_g: 1e6
