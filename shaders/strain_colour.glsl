// crackle: the beam-strain colour code (Timar & Kun, Fig. 2) as a piecewise-linear map of
// s = eps / range over colour stops.
//
// Inputs:
//   uniform float crackleStrainRange;  the symmetric colour range of eps (> 0). VTK declares
//                                      it from the actor's custom fragment uniforms.
//   crackleStopCount, crackleStopPos[], crackleStopColour[]: constants that the renderer
//                                      writes in place of the marker line below, from the
//                                      same C++ table (render/strain_colour.cpp) that builds
//                                      the colour bar, so beams and bar cannot disagree.
//CRACKLE::StrainStops

vec3 crackleStrainColour(float eps)
{
  float s = clamp(eps / crackleStrainRange, -1.0, 1.0);
  for (int k = 1; k < crackleStopCount; ++k)
  {
    if (s <= crackleStopPos[k])
    {
      float f = clamp((s - crackleStopPos[k - 1]) / (crackleStopPos[k] - crackleStopPos[k - 1]), 0.0, 1.0);
      return mix(crackleStopColour[k - 1], crackleStopColour[k], f);
    }
  }
  return crackleStopColour[crackleStopCount - 1];
}
