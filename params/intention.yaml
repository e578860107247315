# Parameters of the intention node. The MLLM key is never a parameter: it is read from the
# environment variable named by mllm.api_key_env.
intention:
  ros__parameters:
    backend: rule            # rule (offline parser) | mllm (OpenAI-compatible server)
    service_name: /afforddex/parse_intention
    instruction_topic: /afforddex/instruction
    preload_text_encoder: true
    mllm.base_url: https://api.openai.com/v1   # or a local vLLM / Ollama: http://127.0.0.1:8000/v1
    mllm.model: gpt-4o
    mllm.timeout_s: 20.0
    mllm.api_key_env: OPENAI_API_KEY
