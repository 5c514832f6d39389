#version 330 core
// Flat shading (the normal is the face's), a sun and a sky ambient, distance fog into the
// horizon colour, and the paper's correctness views.
in vec3 v_normal;
in vec3 v_color;
in vec3 v_view;
in float v_height;

uniform vec3 u_sun;           // direction the light travels, unit
uniform vec3 u_horizon;       // fog colour
uniform vec2 u_fog;           // start, end (metres)
uniform int u_mode;           // 0 final, 1 grey by normal, 2 grey by height, 3 flat colours, 4 by level
uniform vec2 u_height_range;  // metres, for mode 2
uniform int u_water;          // 1: animate the tint
uniform float u_time;
uniform int u_lines;          // 1: wireframe overlay colour
uniform vec3 u_level_color;   // mode 4: the tile's level as a colour
uniform int u_level_tile;     // mode 4: 1 while drawing terrain (the rest is drawn as in mode 0)
uniform int u_cloud;          // 1: a cloud
out vec4 frag;

void main() {
    if (u_lines == 1) {
        frag = vec4(0.06, 0.07, 0.06, 1.0);
        return;
    }
    vec3 n = normalize(v_normal);
    vec3 c = v_color;
    int mode = (u_mode == 4 && u_level_tile == 0) ? 0 : u_mode;
    if (mode == 1) c = vec3(clamp((n.y - 0.5) / 0.5, 0.0, 1.0));
    else if (mode == 2) c = vec3(clamp((v_height - u_height_range.x) / (u_height_range.y - u_height_range.x), 0.0, 1.0));
    else if (mode == 4) c = u_level_color * (0.55 + 0.45 * max(dot(n, -u_sun), 0.0));
    vec3 lit = c;
    if (mode == 0) {
        float sun = max(dot(n, -u_sun), 0.0);
        float sky = 0.5 + 0.5 * n.y;
        lit = c * (0.40 + 0.22 * sky + 0.60 * sun);
        if (u_water == 1) lit *= 0.93 + 0.07 * sin(u_time * 1.3 + v_view.x * 0.045 + v_view.z * 0.061);
        // Clouds scatter light through themselves: a soft, wrapped, nearly white shade instead
        // of the hard facets that made them look like rocks (the path tracer's look).
        if (u_cloud == 1) lit = vec3(1.0, 1.0, 1.02) * (0.80 + 0.20 * (0.5 + 0.5 * dot(n, -u_sun))) * (0.92 + 0.08 * n.y);
    }
    // Aerial perspective: a haze that thickens with distance and ends in the horizon colour
    // at the edge of the drawn world (u_fog.y), so the far view fades out instead of ending.
    float d = length(v_view);
    float f = clamp((d - u_fog.x) / (u_fog.y - u_fog.x), 0.0, 1.0);
    frag = vec4(mix(lit, u_horizon, f), 1.0);
}
