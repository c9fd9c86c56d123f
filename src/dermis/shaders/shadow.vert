// shadow.vert: positions for a shadow map. World position goes to shadow.frag, which stores the
// linear light distance (see common_shadow.glsl). Inputs: in_position in mm, object space.

uniform mat4 u_model;
uniform mat4 u_light_view_projection;

in vec3 in_position;
out vec3 v_world;

void main() {
    vec4 world = u_model * vec4(in_position, 1.0);
    v_world = world.xyz;
    gl_Position = u_light_view_projection * world;
}
