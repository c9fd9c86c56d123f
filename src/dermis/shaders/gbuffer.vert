// gbuffer.vert: transforms a mesh for the G-buffer pass.
// Inputs (object space, mm): in_position, in_normal (unit), in_uv, in_curvature (1/mm, per-vertex
// mean curvature magnitude computed and smoothed on load, dermis.render.curvature).

uniform mat4 u_model;
uniform mat3 u_normal_matrix;
uniform mat4 u_view_projection;

in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;
in float in_curvature;

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out float v_curvature;

void main() {
    vec4 world = u_model * vec4(in_position, 1.0);
    v_world = world.xyz;
    v_normal = u_normal_matrix * in_normal;
    v_uv = in_uv;
    v_curvature = in_curvature;
    gl_Position = u_view_projection * world;
}
