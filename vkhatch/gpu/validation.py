"""Collects Vulkan validation-layer messages so tests (and users) can see them.

The `vulkan` package routes every debug-utils messenger through one module-global
Python callback, so a single dispatcher here hands each message to the log of the
context that registered it (identified through pUserData).
"""

from __future__ import annotations

import os
import threading
from dataclasses import dataclass, field

from vkhatch.gpu import vk

VALIDATION_LAYER = "VK_LAYER_KHRONOS_validation"

SEVERITY_NAMES = {
    vk.VK_DEBUG_UTILS_MESSAGE_SEVERITY_VERBOSE_BIT_EXT: "verbose",
    vk.VK_DEBUG_UTILS_MESSAGE_SEVERITY_INFO_BIT_EXT: "info",
    vk.VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT: "warning",
    vk.VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT: "error",
}


@dataclass(frozen=True)
class ValidationMessage:
    severity: str
    message_id: str
    text: str

    def __str__(self) -> str:
        return f"[{self.severity}] {self.message_id}: {self.text}"


@dataclass
class ValidationLog:
    """Messages reported by the validation layer for one context, in order."""

    messages: list[ValidationMessage] = field(default_factory=list)

    def take(self) -> list[ValidationMessage]:
        """Return and forget the messages collected so far."""
        with _lock:
            taken, self.messages = self.messages, []
        return taken


_lock = threading.Lock()
_logs: dict[int, ValidationLog] = {}
_unclaimed: list[ValidationMessage] = []  # messages of contexts closed since the last take_all()
_next_id = 1


def validation_requested(explicit: bool | None) -> bool:
    """An explicit argument wins; otherwise VKHATCH_VALIDATION=1 turns validation on."""
    if explicit is not None:
        return explicit
    return os.environ.get("VKHATCH_VALIDATION", "0").strip().lower() in ("1", "true", "yes", "on")


def register_log() -> tuple[int, ValidationLog]:
    global _next_id
    with _lock:
        log_id = _next_id
        _next_id += 1
        log = ValidationLog()
        _logs[log_id] = log
    return log_id, log


def unregister_log(log_id: int) -> None:
    with _lock:
        log = _logs.pop(log_id, None)
        if log is not None:
            _unclaimed.extend(log.messages)


def take_all() -> list[ValidationMessage]:
    """Every message reported so far by any context, open or closed; then forget them."""
    with _lock:
        taken = list(_unclaimed)
        _unclaimed.clear()
        for log in _logs.values():
            taken.extend(log.messages)
            log.messages = []
    return taken


def _dispatch(severity, types, callback_data, user_data) -> int:
    log_id = int(vk.ffi.cast("uintptr_t", user_data))
    message_id = callback_data.pMessageIdName
    text = callback_data.pMessage
    message = ValidationMessage(
        severity=SEVERITY_NAMES.get(severity, str(severity)),
        message_id=vk.ffi.string(message_id).decode("utf-8", "replace") if message_id else "",
        text=vk.ffi.string(text).decode("utf-8", "replace") if text else "",
    )
    with _lock:
        log = _logs.get(log_id)
        if log is not None:
            log.messages.append(message)
    return vk.VK_FALSE


def validation_features():
    """Turn on synchronization validation too: missing barriers are reported like any error."""
    return vk.VkValidationFeaturesEXT(
        pEnabledValidationFeatures=[vk.VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT],
    )


def messenger_create_info(log_id: int):
    """The create-info for a messenger that reports warnings and errors of every type."""
    return vk.VkDebugUtilsMessengerCreateInfoEXT(
        messageSeverity=(
            vk.VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | vk.VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT
        ),
        messageType=(
            vk.VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT
            | vk.VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT
            | vk.VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT
        ),
        pfnUserCallback=_dispatch,
        pUserData=vk.ffi.cast("void*", log_id),
    )
