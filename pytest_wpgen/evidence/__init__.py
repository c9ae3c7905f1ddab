"""What a person looks at: Rerun recordings of cases (:mod:`.recording`), pictures of a search
(:mod:`.plotting`) and the one colour map both use (:mod:`.colours`).
"""
