#version 330 core
// The sky gradient: horizon colour (the fog's) up to a deeper zenith blue, and a soft sun.
in vec2 v_ndc;
uniform mat4 u_inv_view_proj;
uniform vec3 u_horizon;
uniform vec3 u_zenith;
uniform vec3 u_sun;
out vec4 frag;
void main() {
    vec4 far = u_inv_view_proj * vec4(v_ndc, 1.0, 1.0);
    vec3 dir = normalize(far.xyz / far.w);
    float up = clamp(dir.y, 0.0, 1.0);
    vec3 c = mix(u_horizon, u_zenith, pow(up, 0.6));
    c += vec3(1.0, 0.9, 0.7) * pow(max(dot(dir, -u_sun), 0.0), 200.0);
    frag = vec4(c, 1.0);
}
