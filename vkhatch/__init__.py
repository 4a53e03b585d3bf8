"""vkhatch: pen-and-ink hatching of 3D scenes on Vulkan compute shaders.

    import vkhatch
    picture = vkhatch.render("bunny.obj", size=(800, 600), light=(1, 1, 1))

For many frames, keep a `vkhatch.Renderer`: changing lights or style re-runs only
the compute passes on the G-buffer it already has. `vkhatch.turntable` renders a camera
or light orbit to MP4, GIF or PNG frames; `vkhatch.batch` renders many files.
"""

from vkhatch.animation import turntable
from vkhatch.billboard import Billboard, Primitive
from vkhatch.errors import DeviceError, InputError, VkhatchError
from vkhatch.presets import PRESETS, as_style, load_style_file
from vkhatch.quality import QUALITIES
from vkhatch.renderer import Renderer, render
from vkhatch.scene import Camera, Light, Material, fit_camera, load_mesh
from vkhatch.scene_file import load_scene
from vkhatch.scene_model import Scene, SceneObject
from vkhatch.scene_plan import ScenePlan, explain_scene, plan_scene
from vkhatch.style import Application, BrushStyle, HatchingStyle

__all__ = [
    "Application",
    "Billboard",
    "BrushStyle",
    "Camera",
    "DeviceError",
    "HatchingStyle",
    "InputError",
    "Light",
    "Material",
    "PRESETS",
    "Primitive",
    "QUALITIES",
    "Renderer",
    "Scene",
    "SceneObject",
    "ScenePlan",
    "VkhatchError",
    "as_style",
    "explain_scene",
    "fit_camera",
    "load_mesh",
    "load_scene",
    "load_style_file",
    "plan_scene",
    "render",
    "turntable",
]
