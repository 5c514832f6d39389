#version 330 core
// Terrain, water, instanced models and clouds. Positions arrive relative to their tile (or
// model); u_offset moves them into the camera-centred frame, so precision does not depend on
// how far from the origin the camera is.
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
layout(location = 3) in vec4 i_pos_scale;  // instanced: position in the tile, uniform scale
layout(location = 4) in vec4 i_rot;        // instanced: unit quaternion (x, y, z, w)

uniform mat4 u_view_proj;
uniform vec3 u_offset;       // tile origin minus camera position, metres
uniform int u_placement;     // 0 plain, 1 per-instance attributes, 2 u_model_*
uniform vec4 u_model_rot;
uniform float u_model_scale;
uniform vec3 u_model_pos;
uniform vec2 u_object_fade;  // instanced objects shrink away between these distances (metres)

out vec3 v_normal;
out vec3 v_color;
out vec3 v_view;     // position relative to the eye
out float v_height;  // world height, metres

vec3 rotate(vec4 q, vec3 v) { return v + 2.0 * cross(q.xyz, cross(q.xyz, v) + q.w * v); }

void main() {
    vec3 p = a_pos;
    vec3 n = a_normal;
    if (u_placement == 1) {
        // Objects live on level-0 tiles only: they shrink away about their anchors before those
        // end, so nothing pops where the coarser levels begin.
        float d = length(i_pos_scale.xyz + u_offset);
        float keep = 1.0 - smoothstep(u_object_fade.x, u_object_fade.y, d);
        p = rotate(i_rot, p * (i_pos_scale.w * keep)) + i_pos_scale.xyz;
        n = rotate(i_rot, n);
    } else if (u_placement == 2) {
        p = rotate(u_model_rot, p * u_model_scale) + u_model_pos;
        n = rotate(u_model_rot, n);
    }
    v_view = p + u_offset;
    v_normal = n;
    v_color = a_color;
    v_height = p.y;
    gl_Position = u_view_proj * vec4(v_view, 1.0);
}
