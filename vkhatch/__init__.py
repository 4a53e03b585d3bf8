"""vkhatch: pen-and-ink hatching of 3D scenes on Vulkan compute shaders.

    import vkhatch
    picture = vkhatch.render("bunny.obj", size=(800, 600), light=(1, 1, 1))

For many frames, keep a `vkhatch.Renderer`: changing lights or style re-runs only
the compute passes on the G-buffer it already has. `vkhatch.turntable` renders a camera
or light orbit to MP4, GIF or PNG frames; `vkhatch.batch` renders many files.
"""

from vkhatch.app.animation import turntable
from vkhatch.errors import DeviceError, InputError, VkhatchError
from vkhatch.io.mesh_file import load_mesh
from vkhatch.io.scene_file import load_scene
from vkhatch.io.style_file import as_style, load_style_file
from vkhatch.model.billboard import Billboard, Primitive
from vkhatch.model.camera import Camera, fit_camera
from vkhatch.model.light import Light, Material
from vkhatch.model.presets import PRESETS
from vkhatch.model.quality import QUALITIES
from vkhatch.model.scene import Scene, SceneObject
from vkhatch.model.style import Application, BrushStyle, HatchingStyle
from vkhatch.plan.scene import ScenePlan, explain_scene, plan_scene
from vkhatch.rendering.renderer import Renderer, render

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
