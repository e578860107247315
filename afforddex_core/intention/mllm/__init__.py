"""The MLLM backend: any OpenAI-compatible chat server (GPT-4o, vLLM, Ollama serving a VLM)."""

from afforddex_core.intention.mllm.backend import MllmConfig, MllmParser

__all__ = ["MllmConfig", "MllmParser"]
