#version 450 core
// A round point with a one-pixel dark rim (points of 4 pixels and more), so that yellow and white VPLs stay
// visible on bright, lit surfaces.
layout(location = 0) flat in vec3 vColour;
uniform float uPointSize;  // pixels
layout(location = 0) out vec4 oDisplay;

const float ML_RIM_PIXELS = 1.0;
const float ML_RIM_MIN_POINT_PIXELS = 4.0;  // smaller points would be all rim
const float ML_RIM_BRIGHTNESS = 0.15;

void main() {
  float r = length(gl_PointCoord * 2.0 - 1.0);  // 0 at the centre, 1 at the edge
  if (r > 1.0) discard;
  float rimInner = uPointSize >= ML_RIM_MIN_POINT_PIXELS ? 1.0 - 2.0 * ML_RIM_PIXELS / uPointSize : 1.0;
  oDisplay = vec4(r > rimInner ? vColour * ML_RIM_BRIGHTNESS : vColour, 1.0);
}
