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
    "ks": 0.25,
    "shininess": 18.0,
    "ambient": [
      0.9,
      0.5,
      0.4
    ],
    "diffuse": [
      0.85,
      0.58,
      0.48
    ],
    "specular": [
      1.0,
      0.9,
      0.85
    ]
  },
  "ambient_light": [
    0.2,
    0.08,
    0.06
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
        0.95,
        0.9
      ],
      "intensity": 0.95
    },
    {
      "type": "directional",
      "direction": [
        0.7,
        -0.3,
        0.35
      ],
      "color": [
        0.7,
        0.75,
        1.0
      ],
      "intensity": 0.3
    }
  ]
}
''')
