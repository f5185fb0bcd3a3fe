  // crackle: pass the beam strain to the fragment stage.
  crackleEpsVSOut = crackleEps;
