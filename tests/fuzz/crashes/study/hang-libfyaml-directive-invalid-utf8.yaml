%# R: ÿÿÿÿÿÿÿol: 1e-5od geometry of the shell's web
  #]needs more: the slot's corners (helix τττττττττττττττττττττττττττττττττττττττττττs 4:/00
  xtol: 1e-5
