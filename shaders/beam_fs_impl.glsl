  // crackle: the beam's colour is the strain colour code, unlit (after VTK's lighting code).
  gl_FragData[0] = vec4(crackleStrainColour(crackleEpsVSOut), 1.0);
