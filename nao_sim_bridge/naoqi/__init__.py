"""NAOqi (NAO V3.3..V5): DCM/ALMemory facts, the ``naoqi_bridge`` node and the ``fake_naoqi`` session."""
