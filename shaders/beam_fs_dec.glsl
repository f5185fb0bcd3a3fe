// crackle: fragment-shader declarations added after VTK's colour declarations;
// strain_colour.glsl follows.
in float crackleEpsVSOut;
