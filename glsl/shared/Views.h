#pragma once
// How tonemap shows a buffer (the `mode` of a pass's debug view; `manylights passes` lists the views). Shared by
// the pass descriptors (C++) and tonemap.frag.
#define ML_VIEW_RADIANCE 0        // linear radiance through the OpenColorIO display transform
#define ML_VIEW_NORMAL 1          // unit vectors as 0.5 n + 0.5 (black where zero)
#define ML_VIEW_DEPTH 2           // distance / far as grey (R channel)
#define ML_VIEW_LIGHT_DISTANCE 3  // layer 0 of a distance array (m), / far as grey
#define ML_VIEW_ARRAY_RADIANCE 4  // layer 0 of an RSM flux array (rgb flux, a = texel solid angle), shown per
                                  // steradian (reflected intensity) so the size of a texel does not set the
                                  // brightness
#define ML_VIEW_HEAT_MAP 5        // samples per pixel (R) in false colour; capped windows (G) in red
// The heat map's top of the scale: R = this is white.
#define ML_HEAT_MAP_FULL_SCALE 512.0
#define ML_VIEW_STRETCHED 7       // a 2D texture of any size stretched to the view, as radiance (debug images)
#define ML_VIEW_LEVELS 8          // a small integer per pixel (R) in distinct colours (vpl_gather's shading
                                  // level: 0 = full resolution); negative R (background) black
#define ML_VIEW_ATLAS_DEPTH 6     // a whole depth atlas stretched to the view, distance / far as grey (x 2, near =
                                  // dark), empty texels (holes) in dark red
