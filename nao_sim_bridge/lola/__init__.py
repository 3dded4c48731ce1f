"""LoLA (NAO V6): protocol facts, socket link, the ``lola_bridge`` node and the ``fake_lola`` server."""
