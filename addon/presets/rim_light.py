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
    "ks": 0.6,
    "shininess": 40.0,
    "ambient": [
      0.3,
      0.3,
      0.35
    ],
    "diffuse": [
      0.25,
      0.25,
      0.3
    ],
    "specular": [
      1.0,
      1.0,
      1.0
    ]
  },
  "ambient_light": [
    0.03,
    0.03,
    0.04
  ],
  "lights": [
    {
      "type": "directional",
      "direction": [
        -0.9,
        0.3,
        -0.35
      ],
      "color": [
        0.5,
        0.75,
        1.0
      ],
      "intensity": 3.0
    },
    {
      "type": "directional",
      "direction": [
        0.9,
        0.15,
        -0.35
      ],
      "color": [
        1.0,
        0.6,
        0.3
      ],
      "intensity": 3.0
    },
    {
      "type": "directional",
      "direction": [
        0.0,
        0.2,
        1.0
      ],
      "color": [
        1.0,
        1.0,
        1.0
      ],
      "intensity": 0.25
    }
  ]
}
''')
