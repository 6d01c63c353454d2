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
    "kd": 1.0,
    "ks": 0.06,
    "shininess": 6.0,
    "ambient": [
      0.7,
      0.6,
      0.55
    ],
    "diffuse": [
      0.62,
      0.5,
      0.42
    ],
    "specular": [
      1.0,
      1.0,
      1.0
    ]
  },
  "ambient_light": [
    0.08,
    0.07,
    0.07
  ],
  "lights": [
    {
      "type": "directional",
      "direction": [
        -0.55,
        0.65,
        0.55
      ],
      "color": [
        1.0,
        0.98,
        0.95
      ],
      "intensity": 1.0
    },
    {
      "type": "directional",
      "direction": [
        0.7,
        -0.3,
        0.35
      ],
      "color": [
        0.9,
        0.85,
        0.8
      ],
      "intensity": 0.25
    }
  ]
}
''')
