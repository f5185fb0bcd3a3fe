// crackle: vertex-shader declarations added after VTK's colour declarations.
// crackleEps is the beam's axial strain, mapped from the point array "crackle_eps".
in float crackleEps;
out float crackleEpsVSOut;
