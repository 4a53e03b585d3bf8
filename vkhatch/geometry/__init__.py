"""Host-side geometry computed once per mesh: direction fields and the parametrizations made
from them (no Vulkan here)."""
