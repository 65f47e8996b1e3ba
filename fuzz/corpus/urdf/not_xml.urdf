{"robot": {"name": "exo", "joints": 12}}
