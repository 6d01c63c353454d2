# MatCap Creator preset. The recipe is JSON (docs/recipe.md).
import bpy
bpy.ops.matcap.apply_recipe(recipe=r'''
{
  "version": 1,
  "size": 512,
  "samples": "adaptive",
  "rotation": [
    0.0,
    0.0,
    0.0
  ],
  "flip": false,
  "texture": null,
  "material": {
    "ka": 1.0,
    "kd": 1.1,
    "ks": 1.5,
    "shininess": 3000.0,
    "ambient": [
      0.2,
      0.5,
      0.8
    ],
    "diffuse": [
      0.25,
      0.6,
      0.95
    ],
    "specular": [
      1.0,
      1.0,
      1.0
    ]
  },
  "ambient_light": [
    0.3,
    0.3,
    0.3
  ],
  "lights": [
    {
      "type": "directional",
      "direction": [
        -0.4,
        0.6,
        0.7
      ],
      "color": [
        1.0,
        1.0,
        1.0
      ],
      "intensity": 1.0
    }
  ]
}
''')
