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
    "ks": 1.0,
    "shininess": 150.0,
    "ambient": [
      0.6,
      0.05,
      0.05
    ],
    "diffuse": [
      0.65,
      0.04,
      0.04
    ],
    "specular": [
      1.0,
      1.0,
      1.0
    ]
  },
  "ambient_light": [
    0.04,
    0.04,
    0.05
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
      "intensity": 1.1
    },
    {
      "type": "directional",
      "direction": [
        0.7,
        -0.3,
        0.35
      ],
      "color": [
        0.6,
        0.7,
        1.0
      ],
      "intensity": 0.35
    },
    {
      "type": "directional",
      "direction": [
        0.2,
        0.9,
        -0.3
      ],
      "color": [
        1.0,
        1.0,
        1.0
      ],
      "intensity": 0.4
    }
  ]
}
''')
