// vb_colormaps.h: colour ramps. A ramp is `count` stops (position, r, g, b), positions
// ascending in [0, 1], colours linear RGB; between stops the colour is linear in linear RGB;
// outside the first and last stop it is held. `bands` > 0 quantizes t into that many steps
// first (banded maps such as Bozo's).
#pragma once
#include "vb_inline.h"

VB_INLINE float3 vb_colormap(__global const float4* stops, int count, float t, int bands) {
    if (bands > 0) t = (floor(t * (float)bands) + 0.5f) / (float)bands;
    if (t <= stops[0].x) return stops[0].yzw;
    for (int i = 1; i < count; ++i) {
        float4 hi = stops[i];
        if (t <= hi.x) {
            float4 lo = stops[i - 1];
            float w = (t - lo.x) / (hi.x - lo.x);
            return lo.yzw + w * (hi.yzw - lo.yzw);
        }
    }
    return stops[count - 1].yzw;
}
