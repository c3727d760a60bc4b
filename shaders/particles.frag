// Sphere impostors, fragment stage: the sprite's coordinate gives the sphere normal, the
// fragment's true depth goes to gl_FragDepth (so spheres intersect correctly), and a
// directional light shades it: ambient + Lambert diffuse + Blinn-Phong specular.
#version 330 core

in vec3 v_center;
in float v_t;

uniform mat4 u_proj;
uniform float u_radius;
uniform vec3 u_light_dir;  // towards the light, view space, normalized
uniform sampler1D u_colormap;

out vec4 frag_color;

void main() {
  vec2 c = gl_PointCoord * 2.0 - 1.0;
  c.y = -c.y;  // gl_PointCoord grows downwards
  float r2 = dot(c, c);
  if (r2 > 1.0) discard;
  vec3 n = vec3(c, sqrt(1.0 - r2));

  vec3 p = v_center + n * u_radius;
  vec4 clip = u_proj * vec4(p, 1.0);
  float ndc_z = clip.z / clip.w;
  gl_FragDepth = 0.5 * (gl_DepthRange.diff * ndc_z + gl_DepthRange.near + gl_DepthRange.far);

  vec3 base = texture(u_colormap, v_t).rgb;
  float diffuse = max(dot(n, u_light_dir), 0.0);
  vec3 h = normalize(u_light_dir + normalize(-p));
  float specular = diffuse > 0.0 ? pow(max(dot(n, h), 0.0), 48.0) : 0.0;
  vec3 color = base * (0.22 + 0.78 * diffuse) + vec3(0.4) * specular;
  frag_color = vec4(color, 1.0);
}
