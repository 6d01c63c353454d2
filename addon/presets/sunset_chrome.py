# MatCap Creator preset. The recipe is JSON (docs/recipe.md).
import bpy
bpy.ops.matcap.apply_recipe(recipe=r'''
{
  "version": 1,
  "size": 512,
  "samples": "adaptive",
  "rotation": [0.0, 0.0, 0.0],
  "flip": false,
  "texture": null,
  "material": {
    "ka": 0.0,
    "kd": 0.35,
    "ks": 0.9,
    "shininess": 400.0,
    "ambient": [0.0, 0.0, 0.0],
    "diffuse": [0.8, 0.8, 0.82],
    "specular": [0.95, 0.93, 0.9]
  },
  "ambient_light": [0.0, 0.0, 0.0],
  "lights": [],
  "environment": {"world": "sunset.exr", "strength": 1.0, "rotation": [0.0, 0.0, 0.0]}
}
''')
